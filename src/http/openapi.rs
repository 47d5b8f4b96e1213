//! The service's OpenAPI 3.1 document, generated from the code.
//!
//! Schemas come from `#[derive(utoipa::ToSchema)]` on the DTOs in
//! [`crate::api`]; operations from `#[utoipa::path]` on the handlers in
//! [`super::routes`] and [`super::sessions`]. Error responses are built in
//! [`super::responses`] from [`ErrorCode::ALL`], so every code appears under
//! the status it answers with and a new code is documented without touching
//! this file. The request examples ([`super::examples`]) are the
//! repository's own `examples/*.json` files. Imports run one way: this
//! module names the handlers, the handlers name only `responses` and
//! `examples`.
//!
//! `rrtformer openapi` prints [`document_json`]; CI diffs it against the
//! committed `openapi/openapi.json` and validates it.

use std::sync::LazyLock;

use axum::http::header;
use axum::response::{IntoResponse, Response};

use utoipa::openapi::schema::{ObjectBuilder, Type};
use utoipa::openapi::security::{HttpAuthScheme, HttpBuilder, SecurityScheme};
use utoipa::openapi::{Ref, RefOr};
use utoipa::{Modify, OpenApi};

use super::responses::{
    BadRequest, Conflict, Internal, MethodNotAllowed, NotFound, Overloaded, PayloadTooLarge,
    PreconditionFailed, TooManyRequests, Unauthorized, Unprocessable, UnsupportedMediaType,
};
use super::{maps, routes, sessions, viewer};
use crate::api::maps::MapRef;
use crate::api::problem::{ErrorCode, Problem};
use crate::api::session::{StreamMessage, StreamRequest};

/// The problem media type of every error response.
pub const PROBLEM_JSON: &str = super::error::PROBLEM_JSON;

/// `info.description`.
const DESCRIPTION: &str = "\
Transformer-guided RRT* (RRT*former) path planning as an HTTP/JSON service.

`POST /v1/plan` takes a map (one of five formats, chosen by `map.format`: \
`grid`, `occupancy_grid`, `costmap`, `image`, `obstacles`; or `{\"id\": …}` \
for a map stored with `PUT /v1/maps/{id}`), a start and a goal, and \
answers with a collision-checked path and run statistics. \
`POST /v1/plan/batch` plans many queries on one map. \
`GET /v1/planners` lists the planners and their parameters.

**Request bodies** must be `Content-Type: application/json`. `/v1/plan` also \
accepts `Content-Encoding: gzip` (or `identity`); the body-size limit \
(`max_body_bytes`, default 64 MiB) applies to the decompressed bytes as well. \
Responses are gzip-compressed when the request sends `Accept-Encoding: gzip`.

**Errors** are RFC 9457 `application/problem+json` objects with a stable \
machine-readable `code`; each response below lists the codes its status \
carries. Any path not listed here answers 404 `NOT_FOUND`, and a listed path \
called with another method answers 405 `METHOD_NOT_ALLOWED`. When every \
planning worker is busy and the queue is full, the service answers 503 \
`OVERLOADED` with a `Retry-After` header.

**Authentication** is off by default. When the service is started with API \
keys (`api_keys` in the configuration file or `RRTFORMER_API_KEYS`), every \
`/v1` route needs `Authorization: Bearer <key>`; `/healthz`, `/readyz`, \
`/metrics`, `/openapi.json`, `/docs` and `/viewer` stay open unless `auth_exempt` says \
otherwise.

Every response carries an `x-request-id` header (the request's own, when it \
sent a valid one).";

/// The OpenAPI document (see the module docs).
#[derive(OpenApi)]
#[openapi(
    info(
        title = "rrtformer",
        version = env!("CARGO_PKG_VERSION"),
        description = DESCRIPTION,
        license(name = "MIT OR Apache-2.0", identifier = "MIT OR Apache-2.0"),
    ),
    paths(
        routes::plan,
        routes::planners,
        sessions::handlers::create,
        sessions::handlers::get,
        sessions::handlers::delete,
        sessions::handlers::update,
        sessions::stream::stream,
        maps::plan_batch,
        maps::put_map,
        maps::get_map,
        maps::delete_map,
        maps::list_maps,
        routes::healthz,
        routes::readyz,
        routes::metrics,
        openapi_json,
        routes::docs,
        routes::docs_bundle_js,
        routes::docs_css,
        viewer::page,
        viewer::script,
        viewer::style,
        viewer::examples,
        viewer::example,
    ),
    components(
        schemas(
            Problem,
            ErrorCode,
            StreamRequest,
            StreamMessage,
            MapRef
        ),
        responses(
            BadRequest,
            Unauthorized,
            NotFound,
            MethodNotAllowed,
            Conflict,
            PreconditionFailed,
            PayloadTooLarge,
            UnsupportedMediaType,
            Unprocessable,
            TooManyRequests,
            Internal,
            Overloaded,
        )
    ),
    modifiers(&BearerAuth, &MapFormatDiscriminator),
    tags(
        (name = "planning", description = "Path planning."),
        (name = "sessions", description = "Planning sessions: incremental map, robot and goal updates with re-planning."),
        (name = "maps", description = "Maps stored once and planned on by id."),
        (name = "operations", description = "Health, readiness and metrics."),
        (name = "documentation", description = "This document and its interactive page."),
    ),
)]
pub struct ApiDoc;

/// The name of the bearer security scheme.
pub const SECURITY_SCHEME: &str = "api_key";

/// Adds the `api_key` bearer scheme.
struct BearerAuth;

impl Modify for BearerAuth {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        let components = openapi.components.get_or_insert_with(Default::default);
        components.add_security_scheme(
            SECURITY_SCHEME,
            SecurityScheme::Http(
                HttpBuilder::new()
                    .scheme(HttpAuthScheme::Bearer)
                    .description(Some(
                        "An API key as a bearer token. Only checked when the service is \
                         configured with `api_keys` (or `RRTFORMER_API_KEYS`); auth is off \
                         by default.",
                    ))
                    .build(),
            ),
        );
    }
}

/// The map formats: `format` value and the component schema of its fields.
pub const MAP_FORMATS: [(&str, &str); 5] = [
    ("grid", "GridSpec"),
    ("occupancy_grid", "OccupancyGridSpec"),
    ("costmap", "CostmapSpec"),
    ("image", "ImageSpec"),
    ("obstacles", "ObstaclesSpec"),
];

/// Turns `MapSpec` into a `oneOf` over the five format schemas with a
/// `format` discriminator.
///
/// utoipa renders serde's internally tagged enum as `allOf` of the variant's
/// schema and a `format` object, which is wrong for the variants with
/// `deny_unknown_fields` (their `additionalProperties: false` would reject
/// the `format` key). Here the `format` property (a one-value enum) goes
/// into each variant's own schema instead, which then describes the JSON
/// object exactly as the service reads it.
struct MapFormatDiscriminator;

impl Modify for MapFormatDiscriminator {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        use utoipa::openapi::schema::{OneOfBuilder, Schema};
        let Some(components) = openapi.components.as_mut() else {
            return;
        };
        // No `discriminator`: the stored-map reference has no `format`
        // (each format's `format` enum still tells the formats apart).
        let mut one_of = OneOfBuilder::new();
        for (format, name) in MAP_FORMATS {
            let Some(RefOr::T(Schema::Object(object))) = components.schemas.get_mut(name) else {
                continue;
            };
            let tag = ObjectBuilder::new()
                .schema_type(Type::String)
                .enum_values(Some([format]))
                .description(Some(format!("`{format}`: selects this map format.")))
                .build();
            // `format` first, as in the examples.
            let mut properties = std::mem::take(&mut object.properties);
            properties.shift_insert(0, "format".to_string(), tag.into());
            object.properties = properties;
            object.required.insert(0, "format".to_string());
            one_of = one_of.item(Ref::from_schema_name(name));
        }
        one_of = one_of.item(Ref::from_schema_name("MapRef"));
        let description = "The map, in one of five formats chosen by `format`, or `{\"id\": …}` \
                           for a map stored with `PUT /v1/maps/{id}`. Cells are row-major with \
                           x fastest and y up; cell (0, 0) sits at `origin` (its lower-left \
                           corner). Cell values are ROS occupancy values (−1 unknown, 0–100), \
                           or Nav2 costs (0–255) in a `costmap`.";
        let map_spec = one_of.description(Some(description)).build();
        components
            .schemas
            .insert("MapSpec".to_string(), Schema::OneOf(map_spec).into());
    }
}

/// The document.
pub fn document() -> utoipa::openapi::OpenApi {
    ApiDoc::openapi()
}

/// The document as JSON, with the rules of [`super::openapi_exact`]
/// applied: what is printed and served.
pub fn document_value() -> serde_json::Value {
    let mut doc = serde_json::to_value(document()).expect("the OpenAPI document serialises");
    super::openapi_exact::tighten(&mut doc);
    doc
}

static DOCUMENT_JSON: LazyLock<String> = LazyLock::new(|| {
    let mut text = serde_json::to_string_pretty(&document_value()).expect("JSON values serialise");
    text.push('\n');
    text
});

/// The document as pretty JSON ending in a newline (what `rrtformer
/// openapi` prints and `GET /openapi.json` serves), with the rules of
/// [`super::openapi_exact`] applied. Built once; the router
/// builds it at start-up, so no request ever does.
pub fn document_json() -> &'static str {
    &DOCUMENT_JSON
}

/// `GET /openapi.json`: the OpenAPI document (built once, at start-up).
#[utoipa::path(
    get,
    path = "/openapi.json",
    tag = "documentation",
    operation_id = "openapi",
    summary = "This OpenAPI document",
    description = "The OpenAPI 3.1 document of this service, as `rrtformer openapi` prints it.",
    responses(
        (status = 200, description = "The document.", body = Object,
         content_type = "application/json"),
    ),
)]
pub async fn openapi_json() -> Response {
    (
        [(header::CONTENT_TYPE, "application/json")],
        document_json(),
    )
        .into_response()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::request::PlanRequest;
    use crate::http::examples::{
        plan_example, plan_response_example, PLAN_EXAMPLES, PLAN_RESPONSE_EXAMPLE,
    };
    use crate::http::responses::codes_for_status;
    use utoipa::openapi::path::HttpMethod;

    /// `(method, path)` of every `.route(…)` in `app()`, read from the
    /// source so that a new route without documentation fails here.
    fn routed() -> Vec<(String, String)> {
        let src = include_str!("mod.rs");
        let mut out = Vec::new();
        for chunk in src.split(".route(").skip(1) {
            let chunk = chunk.trim_start();
            let Some(chunk) = chunk.strip_prefix('"') else {
                continue;
            };
            let (path, rest) = chunk.split_once('"').expect("route path literal");
            // The method routers up to the end of this `.route(…)` call:
            // `get(h)`, `get(h).delete(h2)`, … (the chunk ends at the next
            // `.route(`; stop at the first other builder call).
            let rest = rest.split("\n        .").next().unwrap_or(rest);
            for m in ["get", "post", "delete"] {
                let direct = rest
                    .trim_start_matches(',')
                    .trim_start()
                    .starts_with(&format!("{m}("));
                if direct || rest.contains(&format!(").{m}(")) {
                    out.push((m.to_string(), path.to_string()));
                }
            }
        }
        assert!(out.len() >= 9, "parsed too few routes: {out:?}");
        out
    }

    fn method(name: &str) -> HttpMethod {
        match name {
            "get" => HttpMethod::Get,
            "post" => HttpMethod::Post,
            "delete" => HttpMethod::Delete,
            other => panic!("unexpected method router {other}"),
        }
    }

    #[test]
    fn every_route_is_documented_and_nothing_else() {
        let doc = document();
        let routes = routed();
        for (m, path) in &routes {
            let item = doc
                .paths
                .paths
                .get(path)
                .unwrap_or_else(|| panic!("{path} is routed but not documented"));
            let op = match method(m) {
                HttpMethod::Get => item.get.as_ref(),
                HttpMethod::Post => item.post.as_ref(),
                HttpMethod::Delete => item.delete.as_ref(),
                _ => None,
            };
            assert!(op.is_some(), "{m} {path} is routed but not documented");
        }
        for path in doc.paths.paths.keys() {
            assert!(
                routes.iter().any(|(_, p)| p == path),
                "{path} is documented but not routed"
            );
        }
        for required in [
            "/v1/plan",
            "/v1/planners",
            "/healthz",
            "/readyz",
            "/metrics",
            "/openapi.json",
            "/docs",
        ] {
            assert!(doc.paths.paths.contains_key(required), "{required}");
        }
    }

    #[test]
    fn examples_are_real_plan_requests() {
        let json: serde_json::Value = serde_json::from_str(document_json()).unwrap();
        let examples = &json["paths"]["/v1/plan"]["post"]["requestBody"]["content"]
            ["application/json"]["examples"];
        let formats: Vec<&str> = MAP_FORMATS.iter().map(|(f, _)| *f).collect();
        for (name, _, text) in PLAN_EXAMPLES {
            let req: PlanRequest =
                serde_json::from_str(text).unwrap_or_else(|e| panic!("{name}: {e}"));
            let value = &examples[name]["value"];
            assert_eq!(*value, plan_example(name), "{name}");
            // The example in the document is the file, and still a request.
            let again: PlanRequest = serde_json::from_value(value.clone()).unwrap();
            assert_eq!(again.start, req.start);
            let format = value["map"]["format"].as_str().unwrap();
            assert!(formats.contains(&format), "{name}: {format}");
        }
        assert_eq!(examples.as_object().unwrap().len(), PLAN_EXAMPLES.len());
        let response: crate::api::response::PlanResponse =
            serde_json::from_str(PLAN_RESPONSE_EXAMPLE).unwrap();
        let grid: PlanRequest = serde_json::from_str(PLAN_EXAMPLES[0].2).unwrap();
        assert_eq!(response.seed, grid.params.seed.unwrap());
        assert_eq!(response.path.first(), Some(&grid.start.coords(2)));
        assert_eq!(response.path.last(), Some(&grid.goal.coords(2)));
        assert_eq!(
            json["paths"]["/v1/plan"]["post"]["responses"]["200"]["content"]["application/json"]
                ["example"],
            plan_response_example()
        );
    }

    #[test]
    fn error_responses_list_their_codes() {
        let json: serde_json::Value = serde_json::from_str(document_json()).unwrap();
        let responses = &json["components"]["responses"];
        let by_status = [
            ("BadRequest", 400),
            ("Unauthorized", 401),
            ("NotFound", 404),
            ("MethodNotAllowed", 405),
            ("Conflict", 409),
            ("PreconditionFailed", 412),
            ("PayloadTooLarge", 413),
            ("UnsupportedMediaType", 415),
            ("Unprocessable", 422),
            ("TooManyRequests", 429),
            ("Internal", 500),
            ("Overloaded", 503),
        ];
        let mut covered = Vec::new();
        for (name, status) in by_status {
            let r = &responses[name];
            let description = r["description"].as_str().unwrap();
            let content = &r["content"][PROBLEM_JSON];
            assert_eq!(
                content["schema"]["$ref"], "#/components/schemas/Problem",
                "{name}"
            );
            for code in codes_for_status(status) {
                assert!(description.contains(code.as_str()), "{name}: {code:?}");
                let example = &content["examples"][code.as_str()]["value"];
                let problem: Problem = serde_json::from_value(example.clone()).unwrap();
                assert_eq!(problem.code, code);
                assert_eq!(problem.status, status);
                covered.push(code);
            }
        }
        assert_eq!(covered.len(), ErrorCode::ALL.len(), "every code documented");
        let unprocessable = responses["Unprocessable"]["description"].as_str().unwrap();
        for code in [
            "INVALID_MAP",
            "START_OUTSIDE_MAP",
            "GOAL_OUTSIDE_MAP",
            "START_OCCUPIED",
            "GOAL_OCCUPIED",
            "INVALID_PARAMETER",
            "UNKNOWN_PLANNER",
        ] {
            assert!(unprocessable.contains(code), "422 lacks {code}");
        }
        assert_eq!(
            responses["Overloaded"]["headers"]["Retry-After"]["schema"]["type"],
            "integer"
        );
        let plan = &json["paths"]["/v1/plan"]["post"]["responses"];
        for status in ["400", "401", "413", "415", "422", "500", "503"] {
            assert!(plan[status]["$ref"].is_string(), "/v1/plan {status}");
        }
    }

    #[test]
    fn document_shape() {
        let json: serde_json::Value = serde_json::from_str(document_json()).unwrap();
        assert_eq!(json["openapi"], "3.1.0");
        assert_eq!(json["info"]["title"], "rrtformer");
        assert_eq!(json["info"]["version"], env!("CARGO_PKG_VERSION"));
        let description = json["info"]["description"].as_str().unwrap();
        assert!(description.contains("Content-Encoding: gzip"));
        assert_eq!(
            json["components"]["securitySchemes"][SECURITY_SCHEME]["scheme"],
            "bearer"
        );
        for path in ["/v1/plan", "/v1/planners"] {
            let op = json["paths"][path]
                .as_object()
                .unwrap()
                .values()
                .next()
                .unwrap();
            let security = op["security"].as_array().unwrap();
            assert!(security.iter().any(|s| s.get(SECURITY_SCHEME).is_some()));
            // Auth is off by default: anonymous is allowed too.
            assert!(security.iter().any(|s| s.as_object().unwrap().is_empty()));
        }
        assert!(json["paths"]["/healthz"]["get"].get("security").is_none());
        let map = &json["components"]["schemas"]["MapSpec"];
        let one_of = map["oneOf"].as_array().unwrap();
        assert_eq!(one_of.len(), MAP_FORMATS.len() + 1);
        assert_eq!(
            one_of.last().unwrap()["$ref"],
            "#/components/schemas/MapRef"
        );
        for (i, (format, name)) in MAP_FORMATS.into_iter().enumerate() {
            assert_eq!(one_of[i]["$ref"], format!("#/components/schemas/{name}"));
            let variant = &json["components"]["schemas"][name];
            assert_eq!(variant["properties"]["format"]["enum"][0], format, "{name}");
            assert!(variant["required"]
                .as_array()
                .unwrap()
                .contains(&"format".into()));
        }
        assert_eq!(
            json["paths"]["/metrics"]["get"]["responses"]["200"]["content"]
                .as_object()
                .unwrap()
                .keys()
                .collect::<Vec<_>>(),
            ["text/plain"]
        );
        // Deterministic: building twice gives the same text.
        let mut again = serde_json::to_string_pretty(&document_value()).unwrap();
        again.push('\n');
        assert!(
            again == document_json(),
            "the document differs between builds"
        );
    }
}
