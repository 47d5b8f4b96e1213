//! [`tighten`]: the parts of the OpenAPI document that utoipa's derives
//! cannot say, so that the document accepts exactly what the server
//! accepts (schemathesis checks both directions: a schema-valid request
//! the server rejects, and a schema-violating one it accepts).
//!
//! Each rule names the server code that it mirrors. They run on the JSON
//! form of the document, after every utoipa modifier.

use serde_json::{json, Map, Value};

/// Applies every rule to `doc` (an OpenAPI 3.1 document as JSON).
pub fn tighten(doc: &mut Value) {
    if let Some(schemas) = doc
        .pointer_mut("/components/schemas")
        .and_then(Value::as_object_mut)
    {
        grid_cells_exactly_one(schemas);
        grid_sizes_positive(schemas);
        coordinates_per_dimension(schemas);
        update_variants_closed(schemas);
        negate_is_zero_or_one(schemas);
        cell_values_in_ros_range(schemas);
        for schema in schemas.values_mut() {
            unsigned_integers_full_range(schema);
        }
    }
    content_encoding_values(doc);
    map_ids_and_include(doc);
    session_links(doc);
}

/// The `oneOf` alternatives of schema `name` (none when it has no `oneOf`).
fn variants<'a>(schemas: &'a mut Map<String, Value>, name: &str) -> &'a mut [Value] {
    match schemas
        .get_mut(name)
        .and_then(|s| s.get_mut("oneOf"))
        .and_then(Value::as_array_mut)
    {
        Some(v) => v,
        None => &mut [],
    }
}

fn property<'a>(
    schemas: &'a mut Map<String, Value>,
    schema: &str,
    prop: &str,
) -> Option<&'a mut Value> {
    schemas
        .get_mut(schema)?
        .get_mut("properties")?
        .get_mut(prop)
}

/// `decode::grid_fields`: exactly one of `cells` and `cells_base64`.
fn grid_cells_exactly_one(schemas: &mut Map<String, Value>) {
    if let Some(grid) = schemas.get_mut("GridSpec").and_then(Value::as_object_mut) {
        grid.insert(
            "oneOf".into(),
            json!([
                {"required": ["cells"], "properties": {"cells": {"type": "array"}},
                 "not": {"required": ["cells_base64"], "properties": {"cells_base64": {"type": "string"}}}},
                {"required": ["cells_base64"], "properties": {"cells_base64": {"type": "string"}},
                 "not": {"required": ["cells"], "properties": {"cells": {"type": "array"}}}}
            ]),
        );
    }
}

/// `Grid::from_blocked`: every axis has at least one cell (and the
/// occupancy grid's `width` and `height` too).
fn grid_sizes_positive(schemas: &mut Map<String, Value>) {
    if let Some(items) = property(schemas, "GridSpec", "size").and_then(|s| s.get_mut("items")) {
        items["minimum"] = json!(1);
    }
    for (schema, axis) in [
        ("MapMetaData", "width"),
        ("MapMetaData", "height"),
        ("CostmapMetaData", "size_x"),
        ("CostmapMetaData", "size_y"),
    ] {
        if let Some(p) = property(schemas, schema, axis) {
            p["minimum"] = json!(1);
        }
    }
}

/// Points have 2 or 3 coordinates (`engine::job::point_of`, the maps'
/// `origin`, session position updates).
fn coordinates_per_dimension(schemas: &mut Map<String, Value>) {
    let bound = |v: &mut Value| {
        if v.get("type")
            .is_some_and(|t| t == "array" || t == &json!(["array", "null"]))
        {
            v["minItems"] = json!(2);
            v["maxItems"] = json!(3);
        }
    };
    for (schema, prop) in [("GridSpec", "origin"), ("ObstaclesSpec", "origin")] {
        if let Some(p) = property(schemas, schema, prop) {
            bound(p);
        }
    }
    if let Some(coords) = variants(schemas, "Position").first_mut() {
        bound(coords);
    }
    for v in variants(schemas, "Update") {
        if let Some(p) = v.get_mut("properties").and_then(|p| p.get_mut("position")) {
            bound(p);
        }
    }
}

/// `api::session::de`: an update with a key its `type` does not take is
/// refused (the one-pass reader names the key).
fn update_variants_closed(schemas: &mut Map<String, Value>) {
    for v in variants(schemas, "Update") {
        if v.get("type").is_some_and(|t| t == "object") {
            v["additionalProperties"] = json!(false);
        }
    }
}

/// `map::image::NegateFlag`: `negate` is 0, 1, `false` or `true`.
fn negate_is_zero_or_one(schemas: &mut Map<String, Value>) {
    for v in variants(schemas, "NegateFlag") {
        if v.get("type").is_some_and(|t| t == "integer") {
            v["enum"] = json!([0, 1]);
        }
    }
}

/// `map::values`: a cell value is a ROS occupancy value, −1 or 0–100 (the
/// grid's `cells`, an `OccupancyGrid`'s `data`, a patch's `data`).
fn cell_values_in_ros_range(schemas: &mut Map<String, Value>) {
    let bound = |items: Option<&mut Value>| {
        if let Some(items) = items {
            items["minimum"] = json!(-1);
            items["maximum"] = json!(100);
        }
    };
    bound(property(schemas, "GridSpec", "cells").and_then(|c| c.get_mut("items")));
    bound(
        schemas
            .get_mut("OccupancyData")
            .and_then(|o| o.pointer_mut("/oneOf/0/items")),
    );
    for v in variants(schemas, "Update") {
        bound(v.pointer_mut("/properties/data/items"));
    }
    // `decode::costmap`: a costmap value is a uint8.
    if let Some(items) = schemas
        .get_mut("CostmapData")
        .and_then(|o| o.pointer_mut("/oneOf/0/items"))
    {
        items["maximum"] = json!(255);
    }
}

/// Rust's `u64` and `usize` fields (utoipa: `int64` or no format, minimum
/// 0) take 0 to 2^64 − 1, not `int64`'s range: `format: uint64` (the
/// OpenAPI format registry's) with its maximum. Fields with their own
/// maximum or an `enum` keep them.
fn unsigned_integers_full_range(v: &mut Value) {
    match v {
        Value::Object(o) => {
            let integer = o
                .get("type")
                .is_some_and(|t| t == "integer" || t == &json!(["integer", "null"]));
            let unsigned = o
                .get("minimum")
                .and_then(Value::as_f64)
                .is_some_and(|m| m >= 0.0);
            let format = o.get("format").and_then(Value::as_str);
            if integer
                && unsigned
                && matches!(format, None | Some("int64"))
                && !o.contains_key("maximum")
                && !o.contains_key("enum")
            {
                o.insert("format".into(), json!("uint64"));
                o.insert("maximum".into(), json!(u64::MAX));
            }
            o.values_mut().for_each(unsigned_integers_full_range);
        }
        Value::Array(a) => a.iter_mut().for_each(unsigned_integers_full_range),
        _ => {}
    }
}

/// `http::extract`: `Content-Encoding` is `gzip` or `identity`.
fn content_encoding_values(doc: &mut Value) {
    let Some(params) = doc
        .pointer_mut("/paths/~1v1~1plan/post/parameters")
        .and_then(Value::as_array_mut)
    else {
        return;
    };
    for p in params {
        if p["name"] == "Content-Encoding" {
            p["schema"] = json!({"type": "string", "enum": ["gzip", "identity"]});
        }
    }
}

/// `api::maps::valid_map_id`: a map id is 1–128 of `A–Z a–z 0–9 . _ -`
/// (the `{id}` of `/v1/maps/{id}` and a stored map's `{"id": …}`); and
/// `include` takes one value, `map` (`http::maps`, `http::sessions`).
fn map_ids_and_include(doc: &mut Value) {
    const MAP_ID: &str = "^[A-Za-z0-9._-]{1,128}$";
    if let Some(id) = doc.pointer_mut("/components/schemas/MapRef/properties/id") {
        id["pattern"] = json!(MAP_ID);
    }
    let Some(paths) = doc.get_mut("paths").and_then(Value::as_object_mut) else {
        return;
    };
    for (path, item) in paths.iter_mut() {
        let Some(ops) = item.as_object_mut() else {
            continue;
        };
        for op in ops.values_mut() {
            let Some(params) = op.get_mut("parameters").and_then(Value::as_array_mut) else {
                continue;
            };
            for p in params {
                match (p["name"].as_str(), p["in"].as_str()) {
                    (Some("id"), Some("path")) if path.starts_with("/v1/maps/") => {
                        p["schema"]["pattern"] = json!(MAP_ID);
                    }
                    (Some("include"), Some("query")) => {
                        p["schema"] = json!({"type": "string", "enum": ["map"]});
                    }
                    _ => {}
                }
            }
        }
    }
}

/// Links from a created session to the operations on it, so that clients
/// (and stateful testers) know where its `id` goes.
fn session_links(doc: &mut Value) {
    let Some(created) = doc.pointer_mut("/paths/~1v1~1sessions/post/responses/201") else {
        return;
    };
    let link = |op: &str, what: &str| {
        json!({"operationId": op, "parameters": {"id": "$response.body#/id"},
               "description": format!("{what} the session just created.")})
    };
    created["links"] = json!({
        "GetSession": link("get_session", "The state of"),
        "UpdateSession": link("update_session", "Updates to"),
        "StreamSession": link("stream_session", "The update and plan stream of"),
        "DeleteSession": link("delete_session", "Closes"),
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tightened() -> Value {
        super::super::openapi::document_value()
    }

    #[test]
    fn every_rule_finds_its_target() {
        let doc = tightened();
        let s = &doc["components"]["schemas"];
        assert_eq!(s["GridSpec"]["oneOf"].as_array().unwrap().len(), 2);
        assert_eq!(s["GridSpec"]["properties"]["size"]["items"]["minimum"], 1);
        assert_eq!(s["GridSpec"]["properties"]["origin"]["minItems"], 2);
        assert_eq!(s["MapMetaData"]["properties"]["width"]["minimum"], 1);
        assert_eq!(
            s["GridSpec"]["properties"]["cells"]["items"]["maximum"],
            100
        );
        assert_eq!(s["OccupancyData"]["oneOf"][0]["items"]["minimum"], -1);
        assert_eq!(
            s["Update"]["oneOf"][0]["properties"]["data"]["items"]["maximum"],
            100
        );
        assert_eq!(s["Position"]["oneOf"][0]["maxItems"], 3);
        let seed = &s["PlanParams"]["properties"]["seed"];
        assert_eq!(
            (&seed["format"], &seed["maximum"]),
            (&json!("uint64"), &json!(u64::MAX))
        );
        let x = &s["Update"]["oneOf"][0]["properties"]["x"];
        assert_eq!(x["maximum"], json!(u64::MAX));
        // Its own bounds stay.
        let t = &s["PlanParams"]["properties"]["occupied_threshold"];
        assert_eq!(
            (&t["format"], &t["maximum"]),
            (&json!("int64"), &json!(100))
        );
        for v in s["Update"]["oneOf"].as_array().unwrap() {
            assert_eq!(v["additionalProperties"], false, "{v}");
        }
        assert!(s["NegateFlag"]["oneOf"]
            .as_array()
            .unwrap()
            .iter()
            .any(|v| v["enum"] == json!([0, 1])));
        let map_get = &doc["paths"]["/v1/maps/{id}"]["get"]["parameters"];
        assert!(map_get
            .as_array()
            .unwrap()
            .iter()
            .any(|p| p["name"] == "id" && p["schema"]["pattern"] == "^[A-Za-z0-9._-]{1,128}$"));
        assert!(map_get
            .as_array()
            .unwrap()
            .iter()
            .any(|p| p["name"] == "include" && p["schema"]["enum"] == json!(["map"])));
        assert!(s["MapRef"]["properties"]["id"]["pattern"].is_string());
        let enc = &doc["paths"]["/v1/plan"]["post"]["parameters"][0];
        assert_eq!(enc["schema"]["enum"], json!(["gzip", "identity"]));
        let links = &doc["paths"]["/v1/sessions"]["post"]["responses"]["201"]["links"];
        assert_eq!(links.as_object().unwrap().len(), 4);
        // Every linked operation exists.
        let ops: Vec<&Value> = doc["paths"]
            .as_object()
            .unwrap()
            .values()
            .flat_map(|item| item.as_object().unwrap().values())
            .filter_map(|op| op.get("operationId"))
            .collect();
        for l in links.as_object().unwrap().values() {
            assert!(ops.contains(&&l["operationId"]), "{l}");
        }
    }

    #[test]
    fn the_grid_rule_matches_what_the_server_accepts() {
        // Exactly one of cells / cells_base64, as `decode` requires.
        let one_of = tightened()["components"]["schemas"]["GridSpec"]["oneOf"].clone();
        let matches = |grid: Value| {
            one_of
                .as_array()
                .unwrap()
                .iter()
                .filter(|branch| {
                    let has = |k: &str, t: &str| {
                        grid.get(k).is_some_and(|v| match t {
                            "array" => v.is_array(),
                            _ => v.is_string(),
                        })
                    };
                    let req = branch["required"][0].as_str().unwrap();
                    let not = branch["not"]["required"][0].as_str().unwrap();
                    let t = |k: &str| if k == "cells" { "array" } else { "string" };
                    has(req, t(req)) && !has(not, t(not))
                })
                .count()
        };
        assert_eq!(matches(json!({"cells": [0]})), 1);
        assert_eq!(matches(json!({"cells_base64": "AA=="})), 1);
        assert_eq!(matches(json!({"cells": [0], "cells_base64": null})), 1);
        assert_eq!(matches(json!({"cells": [0], "cells_base64": "AA=="})), 0);
        assert_eq!(matches(json!({})), 0);
    }
}
