//! The service's OpenAPI 3.1 document, generated from the code.
//!
//! Schemas come from `#[derive(utoipa::ToSchema)]` on the DTOs in
//! [`crate::api`]; operations from `#[utoipa::path]` on the handlers in
//! [`super::routes`]. Error responses are built here from
//! [`ErrorCode::ALL`], so every code appears under the status it answers
//! with and a new code is documented without touching this file. The request
//! examples are the repository's own `examples/*.json` files.
//!
//! `rrtformer openapi` prints [`document_json`]; CI diffs it against the
//! committed `openapi/openapi.json` and validates it.

use std::sync::LazyLock;

use utoipa::openapi::content::ContentBuilder;
use utoipa::openapi::example::ExampleBuilder;
use utoipa::openapi::header::HeaderBuilder;
use utoipa::openapi::schema::{ObjectBuilder, Type};
use utoipa::openapi::security::{HttpAuthScheme, HttpBuilder, SecurityScheme};
use utoipa::openapi::{Ref, RefOr, Response, ResponseBuilder};
use utoipa::{Modify, OpenApi, ToResponse};

use super::routes;
use crate::api::problem::{ApiError, ErrorCode, Problem};

/// The problem media type of every error response.
pub const PROBLEM_JSON: &str = super::error::PROBLEM_JSON;

/// `info.description`.
const DESCRIPTION: &str = "\
Transformer-guided RRT* (RRT*former) path planning as an HTTP/JSON service.

`POST /v1/plan` takes a map (one of four formats, chosen by `map.format`: \
`grid`, `occupancy_grid`, `image`, `obstacles`), a start and a goal, and \
answers with a collision-checked path and run statistics. \
`GET /v1/planners` lists the planners and their parameters.

**Request bodies** must be `Content-Type: application/json`. `/v1/plan` also \
accepts `Content-Encoding: gzip` (or `identity`); the body-size limit \
(`max_body_bytes`, default 64 MiB) applies to the decompressed bytes as well.

**Errors** are RFC 9457 `application/problem+json` objects with a stable \
machine-readable `code`; each response below lists the codes its status \
carries. Any path not listed here answers 404 `NOT_FOUND`, and a listed path \
called with another method answers 405 `METHOD_NOT_ALLOWED`. When every \
planning worker is busy and the queue is full, the service answers 503 \
`OVERLOADED` with a `Retry-After` header.

**Authentication** is off by default. When the service is started with API \
keys (`api_keys` in the configuration file or `RRTFORMER_API_KEYS`), every \
`/v1` route needs `Authorization: Bearer <key>`; `/healthz`, `/readyz`, \
`/metrics`, `/openapi.json` and `/docs` stay open unless `auth_exempt` says \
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
        super::sessions::create,
        super::sessions::get,
        super::sessions::delete,
        super::sessions::update,
        super::sessions::stream,
        routes::healthz,
        routes::readyz,
        routes::metrics,
        routes::openapi_json,
        routes::docs,
        routes::docs_bundle_js,
        routes::docs_css,
    ),
    components(
        schemas(
            Problem,
            ErrorCode,
            super::sessions::StreamRequest,
            super::sessions::StreamMessage
        ),
        responses(
            BadRequest,
            Unauthorized,
            NotFound,
            MethodNotAllowed,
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
pub const MAP_FORMATS: [(&str, &str); 4] = [
    ("grid", "GridSpec"),
    ("occupancy_grid", "OccupancyGridSpec"),
    ("image", "ImageSpec"),
    ("obstacles", "ObstaclesSpec"),
];

/// Turns `MapSpec` into a `oneOf` over the four format schemas with a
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
        use utoipa::openapi::schema::{Discriminator, OneOfBuilder, Schema};
        let Some(components) = openapi.components.as_mut() else {
            return;
        };
        let mut one_of = OneOfBuilder::new();
        let mut discriminator = Discriminator::new("format");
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
            discriminator
                .mapping
                .insert(format.to_string(), format!("#/components/schemas/{name}"));
        }
        let description = "The map, in one of four formats chosen by `format`. Cells are \
                           row-major with x fastest and y up; cell (0, 0) sits at `origin` \
                           (its lower-left corner). Cell values are ROS occupancy values \
                           (−1 unknown, 0–100).";
        let map_spec = one_of
            .discriminator(Some(discriminator))
            .description(Some(description))
            .build();
        components
            .schemas
            .insert("MapSpec".to_string(), Schema::OneOf(map_spec).into());
    }
}

/// A realistic `detail` for an example problem with `code`.
fn example_detail(code: ErrorCode) -> &'static str {
    match code {
        ErrorCode::InvalidRequest => "missing field `goal` at line 1 column 120",
        ErrorCode::InvalidMap => "grid has 299 cells but size [20, 15] needs 300",
        ErrorCode::MapTooLarge => "2D map has 67108864 cells; the limit is 16777216",
        ErrorCode::StartOutsideMap => "start (25, 2.5) is outside the map",
        ErrorCode::GoalOutsideMap => "goal (17.5, -1) is outside the map",
        ErrorCode::StartOccupied => "start (10.5, 2.5) is in collision",
        ErrorCode::GoalOccupied => "goal (17.5, 2.5) is in collision",
        ErrorCode::InvalidParameter => "goal_bias must be in [0, 1], got 1.5",
        ErrorCode::UnknownPlanner => {
            "unknown planner \"rrt\"; known planners: rrt_star_former, rrt_star, informed_rrt_star"
        }
        ErrorCode::UnsupportedMediaType => "send the body as Content-Type: application/json",
        ErrorCode::PayloadTooLarge => "the body exceeds the limit of 67108864 bytes",
        ErrorCode::NotFound => "no such route; see /openapi.json",
        ErrorCode::MethodNotAllowed => "this route does not take that method; see /openapi.json",
        ErrorCode::Overloaded => "all planning workers are busy and the queue is full; retry later",
        ErrorCode::Unauthorized => "send Authorization: Bearer <api key>",
        ErrorCode::InvalidUpdate => {
            "updates[1]: patch at [95, 0] of size [10, 1] does not fit inside the map of [100, 100] cells"
        }
        ErrorCode::RateLimited => "this session accepts at most 50 update messages per second; slow down",
        ErrorCode::TooManySessions => "the service holds its maximum of 1000 sessions; delete one or retry later",
        ErrorCode::ModelUnavailable => {
            "no learned model for 3D maps is loaded (from models/manifest.json); name another planner"
        }
        ErrorCode::Internal => "the request could not be completed; see the service log",
    }
}

/// The codes a status carries, in [`ErrorCode::ALL`] order.
pub fn codes_for_status(status: u16) -> Vec<ErrorCode> {
    ErrorCode::ALL
        .into_iter()
        .filter(|c| c.http_status() == status)
        .collect()
}

/// A problem+json response for `status`, listing its codes with one example
/// each.
fn problem_response(status: u16, summary: &str) -> Response {
    let codes = codes_for_status(status);
    let list = codes
        .iter()
        .map(|c| format!("`{}` ({})", c.as_str(), c.title().to_lowercase()))
        .collect::<Vec<_>>()
        .join(", ");
    let mut content = ContentBuilder::new().schema(Some(Ref::from_schema_name("Problem")));
    for code in &codes {
        let problem = ApiError::new(*code, example_detail(*code)).to_problem();
        let value = serde_json::to_value(problem).unwrap_or_default();
        content = content.examples_from_iter([(
            code.as_str(),
            ExampleBuilder::new()
                .summary(code.title())
                .value(Some(value))
                .build(),
        )]);
    }
    let mut response = ResponseBuilder::new()
        .description(format!("{summary}. `code` is one of: {list}."))
        .content(PROBLEM_JSON, content.build());
    match status {
        503 => {
            response = response.header(
                "Retry-After",
                HeaderBuilder::new()
                    .schema(
                        ObjectBuilder::new()
                            .schema_type(Type::Integer)
                            .minimum(Some(0)),
                    )
                    .description(Some(
                        "With `OVERLOADED`: seconds to wait before retrying (`retry_after_s`).",
                    ))
                    .build(),
            );
        }
        401 => {
            response = response.header(
                "WWW-Authenticate",
                HeaderBuilder::new()
                    .schema(ObjectBuilder::new().schema_type(Type::String))
                    .description(Some("`Bearer`."))
                    .build(),
            );
        }
        _ => {}
    }
    response.build()
}

macro_rules! problem_responses {
    ($($name:ident = $status:literal, $summary:literal;)*) => {$(
        #[doc = concat!("Reusable response: ", $summary, " (", stringify!($status), ").")]
        pub struct $name;

        impl<'r> ToResponse<'r> for $name {
            fn response() -> (&'r str, RefOr<Response>) {
                (stringify!($name), problem_response($status, $summary).into())
            }
        }
    )*};
}

problem_responses! {
    BadRequest = 400, "The body is not a valid request (malformed JSON, missing or unknown fields, wrong types)";
    Unauthorized = 401, "Auth is on and the request has no valid `Authorization: Bearer <key>`";
    NotFound = 404, "No such route, or no such session (unknown, expired, or created with another API key)";
    MethodNotAllowed = 405, "The route exists but not for this method";
    PayloadTooLarge = 413, "The map has more cells than the configured limit, or the body (also after gzip decompression) is larger than `max_body_bytes`";
    UnsupportedMediaType = 415, "The body is not `application/json`, or its `Content-Encoding` is neither `gzip` nor `identity`";
    Unprocessable = 422, "The request is well-formed but cannot be planned (bad map, start or goal, parameter or planner name)";
    TooManyRequests = 429, "A session received update messages faster than `max_update_rate` (per second); nothing of the rejected message was applied";
    Internal = 500, "A bug; the details are in the service log, not in the response";
    Overloaded = 503, "The service cannot take the request now: every planning worker is busy and the queue is full (retry after `Retry-After` seconds), the learned model is unavailable, or the session limit is reached";
}

/// The request examples: name, summary and file text (the repository's own
/// `examples/*.json`).
pub const PLAN_EXAMPLES: [(&str, &str, &str); 4] = [
    (
        "grid_2d",
        "grid: a 20×15 grid of ROS cell values",
        include_str!("../../examples/grid_2d.json"),
    ),
    (
        "obstacles_2d",
        "obstacles: circles and rectangles on a 20×20 m map",
        include_str!("../../examples/obstacles_2d.json"),
    ),
    (
        "occupancy_grid",
        "occupancy_grid: a ROS nav_msgs/OccupancyGrid as rosbridge sends it",
        include_str!("../../examples/occupancy_grid.json"),
    ),
    (
        "obstacles_3d",
        "obstacles: spheres and boxes in a 10 m cube (3D)",
        include_str!("../../examples/obstacles_3d.json"),
    ),
];

/// The JSON of example `name` from [`PLAN_EXAMPLES`].
///
/// Only called while the document is built, at start-up; the files are
/// compiled in and a unit test proves each parses as a `PlanRequest`.
pub fn plan_example(name: &str) -> serde_json::Value {
    let text = PLAN_EXAMPLES
        .iter()
        .find(|(n, _, _)| *n == name)
        .map(|(_, _, text)| *text)
        .expect("plan_example is only called with names from PLAN_EXAMPLES");
    serde_json::from_str(text).expect("examples/*.json are valid JSON (unit-tested)")
}

/// A real `POST /v1/plan` response: `rrtformer plan examples/grid_2d.json`
/// as captured in `openapi/examples/grid_2d.response.json` (timings are
/// from the machine that ran it).
pub const PLAN_RESPONSE_EXAMPLE: &str =
    include_str!("../../openapi/examples/grid_2d.response.json");

/// [`PLAN_RESPONSE_EXAMPLE`] as JSON (document build only; unit-tested).
pub fn plan_response_example() -> serde_json::Value {
    serde_json::from_str(PLAN_RESPONSE_EXAMPLE)
        .expect("the response example is valid JSON (unit-tested)")
}

/// The document.
pub fn document() -> utoipa::openapi::OpenApi {
    ApiDoc::openapi()
}

static DOCUMENT_JSON: LazyLock<String> = LazyLock::new(|| {
    let mut text = document()
        .to_pretty_json()
        .expect("the OpenAPI document serialises");
    text.push('\n');
    text
});

/// The document as pretty JSON ending in a newline (what `rrtformer
/// openapi` prints and `GET /openapi.json` serves). Built once; the router
/// builds it at start-up, so no request ever does.
pub fn document_json() -> &'static str {
    &DOCUMENT_JSON
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::request::PlanRequest;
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
        assert_eq!(response.path.first(), Some(&grid.start));
        assert_eq!(response.path.last(), Some(&grid.goal));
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
        assert_eq!(map["discriminator"]["propertyName"], "format");
        assert_eq!(map["oneOf"].as_array().unwrap().len(), MAP_FORMATS.len());
        for (format, name) in MAP_FORMATS {
            assert_eq!(
                map["discriminator"]["mapping"][format],
                format!("#/components/schemas/{name}")
            );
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
        let mut again = document().to_pretty_json().unwrap();
        again.push('\n');
        assert_eq!(again, document_json());
    }
}
