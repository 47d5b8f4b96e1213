//! The AsyncAPI 3.0 document of the session stream
//! (`GET /v1/sessions/{id}/stream`), generated from the OpenAPI document.
//!
//! OpenAPI describes the upgrade request only; this document describes the
//! messages on the WebSocket. It owns no schema of its own: the payloads
//! are the `StreamRequest` schema and the `oneOf` variants of the
//! `StreamMessage` schema of [`super::openapi::ApiDoc`], split by their
//! `type` tag into one message each, and `components.schemas` holds every
//! OpenAPI component schema those payloads reach through `$ref`s
//! (`#/components/schemas/X` is the same path in both documents). A new
//! update type, reason or field therefore shows up here without touching
//! this file; a new server message tag does too (as a message the server
//! sends; see [`REPLY_TAGS`]).
//!
//! Convention (AsyncAPI 3): the document describes the application, i.e.
//! the server. What a client sends is `receive` (operation
//! `receiveUpdates`, answered by the `reply` messages `ack` or `error`);
//! what the server pushes is `send` (operation `sendPlans`).
//!
//! `rrtformer asyncapi` prints [`document_yaml`] (`--json`:
//! [`document_json`]); CI diffs it against the committed
//! `openapi/asyncapi.yaml` and validates it against the AsyncAPI 3.0.0 JSON
//! Schema.

use std::collections::BTreeMap;

use serde_json::{json, Map, Value};
use utoipa::OpenApi;

use super::openapi::{ApiDoc, SECURITY_SCHEME};

/// The AsyncAPI version this document follows.
pub const ASYNCAPI_VERSION: &str = "3.0.0";

/// The route of the stream (unit-tested against the router).
pub const STREAM_ADDRESS: &str = "/v1/sessions/{id}/stream";

/// The one channel: a WebSocket connection is one channel.
pub const CHANNEL: &str = "sessionStream";

/// The message a client sends.
pub const REQUEST_MESSAGE: &str = "updateRequest";

/// The server messages that answer a client message (by `seq`); every other
/// `StreamMessage` tag is pushed by the server on its own.
pub const REPLY_TAGS: [&str; 2] = ["ack", "error"];

/// The component schema of client messages.
const REQUEST_SCHEMA: &str = "StreamRequest";

/// The component schema of server messages (a `oneOf` tagged by
/// [`TAG_PROPERTY`]).
const MESSAGE_SCHEMA: &str = "StreamMessage";

/// The property that tags each `StreamMessage` variant.
const TAG_PROPERTY: &str = "type";

/// Where component schemas live, in both documents.
const SCHEMA_REF_PREFIX: &str = "#/components/schemas/";

/// `info.description`.
const DESCRIPTION: &str = "\
The WebSocket stream of a planning session: `GET /v1/sessions/{id}/stream` \
(the HTTP routes, including session creation, are in the OpenAPI document \
`openapi/openapi.json`, served at `/openapi.json`). Messages are JSON text \
frames.

**On connect** the server sends one `plan` message with the session's current \
plan (`reason: null`).

**Client messages** (`updateRequest`) carry one `update` or a batch of \
`updates` (applied in order and atomically) and an optional `seq`. Each is \
answered by exactly one `ack` (applied; `replanned: true` means a `plan` \
message follows) or `error` (rejected, the session unchanged), echoing the \
`seq`; its `code` is one of the HTTP API's stable codes. A frame that is not \
a valid `updateRequest` gets an `error` with `code: INVALID_REQUEST` (with \
`seq: null` when it is not even JSON of that shape), and so does a binary \
frame; a message larger than the service's `max_body_bytes` closes the \
stream with close code 1009 (message too big).

**Plans** are pushed whenever the session's plan changes, whatever changed \
it (this client, another stream client, `POST /v1/sessions/{id}/updates`, or \
the service itself); `reason` says why. Plans coalesce, latest wins: a slow reader receives the newest plan, not every intermediate one, so \
compare `map_version` rather than counting messages.

**Keep-alive**: the server sends a WebSocket ping every 20 s; clients answer \
with a pong (WebSocket libraries do this on their own).

**End**: the stream closes when the session is deleted or expires (idle TTL; \
close code 1000), when the client closes it, or when the service shuts down \
(close code 1001, going away). A `GET` on the route without the WebSocket \
upgrade headers answers 400 `INVALID_REQUEST` as a problem object. A closed stream \
does not come back: `GET /v1/sessions/{id}` answers 404 `NOT_FOUND` for a \
session that is gone; create a new one.

**Authentication**: when the service runs with API keys, the upgrade request \
needs `Authorization: Bearer <key>` (401 before the upgrade otherwise) — or, \
for clients that cannot set headers on a WebSocket handshake (browsers), the key \
as `?access_token=<key>` in the URL — and a session is only visible to the key \
that created it (404 for any other).

**Convention**: this document describes the server (AsyncAPI 3). Client \
messages are operations the server `receive`s; `ack` and `error` are the \
`reply` of that operation; `plan` is an operation the server `send`s.";

/// The document (see the module docs).
pub fn document() -> Value {
    document_for(&serde_json::to_value(ApiDoc::openapi()).unwrap_or_default())
}

/// The document for the OpenAPI document `openapi` (as JSON): [`document`]
/// is this for [`ApiDoc`]. Only its `components.schemas` are read.
pub fn document_for(openapi: &Value) -> Value {
    let openapi_schemas = openapi
        .pointer("/components/schemas")
        .and_then(Value::as_object)
        .cloned()
        .unwrap_or_default();

    let request = openapi_schemas.get(REQUEST_SCHEMA);
    let mut messages = Map::new();
    messages.insert(
        REQUEST_MESSAGE.into(),
        json!({
            "name": REQUEST_MESSAGE,
            "title": "Update request",
            "summary": summary_of(request),
            "contentType": "application/json",
            "payload": { "$ref": format!("{SCHEMA_REF_PREFIX}{REQUEST_SCHEMA}") },
            "correlationId": seq_correlation(),
            "examples": request_examples(),
        }),
    );
    let mut pushed = Vec::new();
    let mut replies = Vec::new();
    for (tag, payload) in server_variants(openapi_schemas.get(MESSAGE_SCHEMA)) {
        let mut message = json!({
            "name": tag,
            "title": format!("`{tag}` message"),
            "summary": summary_of(Some(&payload)),
            "contentType": "application/json",
            "payload": payload,
        });
        if REPLY_TAGS.contains(&tag.as_str()) {
            message["correlationId"] = seq_correlation();
            replies.push(tag.clone());
        } else {
            pushed.push(tag.clone());
        }
        if let Some(examples) = reply_examples(&tag) {
            message["examples"] = examples;
        }
        messages.insert(tag, message);
    }

    let channel_messages: Map<String, Value> = messages
        .keys()
        .map(|name| {
            (
                name.clone(),
                json!({ "$ref": format!("#/components/messages/{name}") }),
            )
        })
        .collect();
    let channel_ref = json!({ "$ref": format!("#/channels/{CHANNEL}") });
    let in_channel = |names: &[String]| -> Vec<Value> {
        names
            .iter()
            .map(|n| json!({ "$ref": format!("#/channels/{CHANNEL}/messages/{n}") }))
            .collect()
    };

    let schemas = reachable_schemas(&messages, &openapi_schemas);

    json!({
        "asyncapi": ASYNCAPI_VERSION,
        "info": {
            "title": "rrtformer session stream",
            "version": env!("CARGO_PKG_VERSION"),
            "description": DESCRIPTION,
            "license": { "name": "MIT OR Apache-2.0" },
        },
        "defaultContentType": "application/json",
        "servers": {
            "local": {
                "host": "localhost:8080",
                "protocol": "ws",
                "description": "`rrtformer serve` with its default address; use `wss` behind a TLS-terminating proxy.",
                "security": [{ "$ref": format!("#/components/securitySchemes/{SECURITY_SCHEME}") }],
            },
        },
        "channels": {
            CHANNEL: {
                "address": STREAM_ADDRESS,
                "title": "Session stream",
                "description": "One WebSocket connection to one session.",
                "parameters": {
                    "id": { "description": "The session id, from `POST /v1/sessions` (`id`)." },
                },
                "messages": channel_messages,
                "bindings": {
                    "ws": {
                        "method": "GET",
                        "headers": {
                            "type": "object",
                            "properties": {
                                "Authorization": {
                                    "type": "string",
                                    "description": "`Bearer <key>`; needed only when the service runs with API keys.",
                                },
                                "X-Session-Key": {
                                    "type": "string",
                                    "description": "Not read by the service: the routing key a sticky ingress hashes on when several replicas run (see docker/README.md, \"Sessions behind several replicas\").",
                                },
                            },
                        },
                        "bindingVersion": "0.1.0",
                    },
                },
            },
        },
        "operations": {
            "receiveUpdates": {
                "action": "receive",
                "title": "Receive updates",
                "summary": "A client sends map, robot or goal updates; each message is answered by `ack` or `error` with its `seq`.",
                "channel": channel_ref.clone(),
                "messages": in_channel(&[REQUEST_MESSAGE.to_string()]),
                "reply": {
                    "channel": channel_ref.clone(),
                    "messages": in_channel(&replies),
                },
            },
            "sendPlans": {
                "action": "send",
                "title": "Send plans",
                "summary": "The server sends the current plan on connect and the newest plan whenever it changes (latest wins).",
                "channel": channel_ref,
                "messages": in_channel(&pushed),
            },
        },
        "components": {
            "messages": messages,
            "schemas": schemas,
            "securitySchemes": {
                SECURITY_SCHEME: {
                    "type": "http",
                    "scheme": "bearer",
                    "description": "An API key as a bearer token on the upgrade request. Only checked when the service is configured with `api_keys` (or `RRTFORMER_API_KEYS`); auth is off by default.",
                },
            },
        },
    })
}

/// [`document`] as YAML (what `rrtformer asyncapi` prints and
/// `openapi/asyncapi.yaml` holds), keys in [`yaml_ordered`] order.
pub fn document_yaml() -> String {
    to_yaml(&document())
}

/// An AsyncAPI document (from [`document_for`]) as YAML, keys in
/// [`yaml_ordered`] order.
pub fn to_yaml(doc: &Value) -> String {
    serde_yaml_ng::to_string(&yaml_ordered(doc)).expect("a JSON value serialises as YAML")
}

/// Keys that come first, in this order, in every YAML mapping: the
/// document's sections as the specification lists them, then the naming
/// fields of an object. The rest follow alphabetically.
const KEY_ORDER: [&str; 14] = [
    "asyncapi",
    "info",
    "defaultContentType",
    "servers",
    "channels",
    "operations",
    "components",
    "title",
    "name",
    "summary",
    "description",
    "address",
    "action",
    "type",
];

/// `value` as YAML with each mapping's keys in [`KEY_ORDER`], then
/// alphabetical order (`serde_json`'s maps are alphabetical only), so the
/// committed file reads top-down and stays deterministic.
fn yaml_ordered(value: &Value) -> serde_yaml_ng::Value {
    use serde_yaml_ng::Value as Yaml;
    match value {
        Value::Object(map) => {
            let mut entries: Vec<(&String, &Value)> = map.iter().collect();
            entries.sort_by_key(|(k, _)| {
                let rank = KEY_ORDER.iter().position(|o| o == k);
                (rank.unwrap_or(KEY_ORDER.len()), k.as_str())
            });
            Yaml::Mapping(
                entries
                    .into_iter()
                    .map(|(k, v)| (Yaml::String(k.clone()), yaml_ordered(v)))
                    .collect(),
            )
        }
        Value::Array(items) => Yaml::Sequence(items.iter().map(yaml_ordered).collect()),
        Value::Null => Yaml::Null,
        Value::Bool(b) => Yaml::Bool(*b),
        Value::Number(n) => serde_yaml_ng::to_value(n).unwrap_or(Yaml::Null),
        Value::String(t) => Yaml::String(t.clone()),
    }
}

/// [`document`] as pretty JSON ending in a newline (`rrtformer asyncapi
/// --json`, for JSON Schema validators).
pub fn document_json() -> String {
    let mut text =
        serde_json::to_string_pretty(&document()).expect("a JSON value serialises as JSON");
    text.push('\n');
    text
}

/// The `StreamMessage` variants as `(tag, schema)`, in schema order. A
/// variant without a one-value `type` enum (the schema changed shape) is
/// named `variant{i}` so that it still appears; the unit tests reject that.
fn server_variants(stream_message: Option<&Value>) -> Vec<(String, Value)> {
    let Some(variants) = stream_message
        .and_then(|s| s.get("oneOf"))
        .and_then(Value::as_array)
    else {
        return Vec::new();
    };
    variants
        .iter()
        .enumerate()
        .map(|(i, v)| {
            (
                variant_tag(v).unwrap_or_else(|| format!("variant{i}")),
                v.clone(),
            )
        })
        .collect()
}

/// The value of the `type` tag a variant schema fixes: its own
/// `properties.type.enum`, or that of one of its `allOf` parts (utoipa
/// renders a newtype variant as `allOf` of the inner schema and the tag).
fn variant_tag(schema: &Value) -> Option<String> {
    if let Some([Value::String(tag)]) = schema
        .pointer(&format!("/properties/{TAG_PROPERTY}/enum"))
        .and_then(Value::as_array)
        .map(Vec::as_slice)
    {
        return Some(tag.clone());
    }
    schema
        .get("allOf")
        .and_then(Value::as_array)?
        .iter()
        .find_map(variant_tag)
}

/// A schema's `description` on one line, for a message `summary`.
fn summary_of(schema: Option<&Value>) -> Value {
    let text = schema
        .and_then(|s| s.get("description"))
        .and_then(Value::as_str)
        .unwrap_or_default();
    Value::String(text.split_whitespace().collect::<Vec<_>>().join(" "))
}

/// The client's `seq` ties an `ack` or `error` to its request.
fn seq_correlation() -> Value {
    json!({
        "description": "The client's `seq`, echoed in the `ack` or `error` that answers it (`null` when it sent none or the frame did not parse).",
        "location": "$message.payload#/seq",
    })
}

/// Examples of client messages (unit-tested to parse as `StreamRequest`).
fn request_examples() -> Value {
    json!([
        {
            "name": "robot_moved",
            "summary": "The robot moved: plan from its new position.",
            "payload": { "seq": 1, "update": { "type": "robot", "position": [4.5, 2.5] } },
        },
        {
            "name": "door_closed_and_new_goal",
            "summary": "A batch, applied atomically: two cells become occupied, and a new goal.",
            "payload": {
                "seq": 2,
                "updates": [
                    { "type": "map_patch", "x": 10, "y": 4, "width": 2, "height": 1, "data": [100, 100] },
                    { "type": "goal", "position": [17.5, 12.5] },
                ],
            },
        },
    ])
}

/// Examples of the reply messages (unit-tested to parse as `StreamMessage`).
fn reply_examples(tag: &str) -> Option<Value> {
    match tag {
        "ack" => Some(json!([{
            "name": "applied_and_replanned",
            "payload": { "type": "ack", "seq": 2, "map_version": 3, "replanned": true },
        }])),
        "error" => Some(json!([{
            "name": "patch_outside_map",
            "payload": {
                "type": "error",
                "seq": 3,
                "code": "INVALID_UPDATE",
                "detail": "updates[0]: patch at [95, 0] of size [10, 1] does not fit inside the map of [100, 100] cells",
            },
        }])),
        _ => None,
    }
}

/// Every OpenAPI component schema reachable by `$ref` from the messages,
/// plus `StreamRequest` and `StreamMessage` themselves (the whole protocol
/// for clients that decode with one type), sorted by name.
fn reachable_schemas(
    messages: &Map<String, Value>,
    openapi_schemas: &Map<String, Value>,
) -> BTreeMap<String, Value> {
    let mut todo: Vec<String> = vec![REQUEST_SCHEMA.into(), MESSAGE_SCHEMA.into()];
    for message in messages.values() {
        schema_refs(message, &mut todo);
    }
    let mut out = BTreeMap::new();
    while let Some(name) = todo.pop() {
        if out.contains_key(&name) {
            continue;
        }
        if let Some(schema) = openapi_schemas.get(&name) {
            schema_refs(schema, &mut todo);
            out.insert(name, schema.clone());
        }
    }
    out
}

/// Appends the names of the component schemas `value` refers to.
fn schema_refs(value: &Value, out: &mut Vec<String>) {
    match value {
        Value::Object(map) => {
            for (key, v) in map {
                match (key.as_str(), v) {
                    ("$ref", Value::String(r)) => {
                        if let Some(name) = r.strip_prefix(SCHEMA_REF_PREFIX) {
                            out.push(name.to_string());
                        }
                    }
                    _ => schema_refs(v, out),
                }
            }
        }
        Value::Array(items) => items.iter().for_each(|v| schema_refs(v, out)),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::session::{StreamMessage, StreamRequest};

    /// Every `$ref` string in `value`, wherever it points.
    fn all_refs(value: &Value, out: &mut Vec<String>) {
        match value {
            Value::Object(map) => {
                for (key, v) in map {
                    match (key.as_str(), v) {
                        ("$ref", Value::String(r)) => out.push(r.clone()),
                        _ => all_refs(v, out),
                    }
                }
            }
            Value::Array(items) => items.iter().for_each(|v| all_refs(v, out)),
            _ => {}
        }
    }

    #[test]
    fn every_ref_resolves_inside_the_document() {
        let doc = document();
        let mut refs = Vec::new();
        all_refs(&doc, &mut refs);
        assert!(refs.len() > 10, "too few refs: {refs:?}");
        for r in &refs {
            let pointer = r
                .strip_prefix('#')
                .unwrap_or_else(|| panic!("{r} is not a local ref"));
            assert!(doc.pointer(pointer).is_some(), "{r} does not resolve");
        }
        // The engine types the plan carries come along.
        for name in [
            "PlanEvent",
            "PlanResponse",
            "Update",
            "ReplanReason",
            "ErrorCode",
        ] {
            assert!(
                doc["components"]["schemas"].get(name).is_some(),
                "{name} missing from components.schemas"
            );
        }
        // ...and nothing the stream does not use.
        assert!(doc["components"]["schemas"].get("PlanRequest").is_none());
    }

    #[test]
    fn every_server_message_tag_has_its_own_message() {
        let openapi = serde_json::to_value(ApiDoc::openapi()).unwrap();
        let variants = server_variants(openapi.pointer("/components/schemas/StreamMessage"));
        let tags: Vec<&str> = variants.iter().map(|(t, _)| t.as_str()).collect();
        for expected in ["plan", "ack", "error"] {
            assert!(tags.contains(&expected), "{expected} not among {tags:?}");
        }
        let doc = document();
        let messages = doc["components"]["messages"].as_object().unwrap();
        for (tag, schema) in &variants {
            assert!(
                !tag.starts_with("variant"),
                "a StreamMessage variant has no `type` tag: {schema}"
            );
            assert_eq!(&messages[tag]["payload"], schema, "{tag}");
            // The payload fixes exactly its own tag.
            assert_eq!(
                variant_tag(&messages[tag]["payload"]).as_deref(),
                Some(tag.as_str())
            );
        }
        assert_eq!(messages.len(), variants.len() + 1, "{:?}", messages.keys());
        assert!(messages.contains_key(REQUEST_MESSAGE));

        // Replies are the receive operation's reply, the rest is sent.
        let reply = doc["operations"]["receiveUpdates"]["reply"]["messages"].to_string();
        let sent = doc["operations"]["sendPlans"]["messages"].to_string();
        for (tag, _) in &variants {
            let r = format!("\"#/channels/{CHANNEL}/messages/{tag}\"");
            let is_reply = REPLY_TAGS.contains(&tag.as_str());
            assert_eq!(reply.contains(&r), is_reply, "{tag}");
            assert_eq!(sent.contains(&r), !is_reply, "{tag}");
        }
        assert_eq!(doc["operations"]["receiveUpdates"]["action"], "receive");
        assert_eq!(doc["operations"]["sendPlans"]["action"], "send");
    }

    /// A new server message and a new schema it uses reach the document
    /// without any change here.
    #[test]
    fn a_new_stream_message_variant_is_picked_up() {
        let mut openapi = serde_json::to_value(ApiDoc::openapi()).unwrap();
        let variants = openapi
            .pointer_mut("/components/schemas/StreamMessage/oneOf")
            .and_then(Value::as_array_mut)
            .unwrap();
        variants.push(json!({
            "type": "object",
            "required": ["type", "health"],
            "properties": {
                "type": { "type": "string", "enum": ["closing"] },
                "health": { "$ref": "#/components/schemas/Health" },
            },
        }));
        assert!(document()["components"]["schemas"].get("Health").is_none());
        let doc = document_for(&openapi);
        assert!(doc["components"]["messages"].get("closing").is_some());
        assert!(doc["components"]["schemas"].get("Health").is_some());
        let sent = doc["operations"]["sendPlans"]["messages"].to_string();
        assert!(
            sent.contains("#/channels/sessionStream/messages/closing"),
            "{sent}"
        );
        let reply = doc["operations"]["receiveUpdates"]["reply"]["messages"].to_string();
        assert!(!reply.contains("closing"), "{reply}");
    }

    #[test]
    fn channel_address_is_the_routed_stream() {
        let src = include_str!("mod.rs");
        let routed = format!(".route(\"{STREAM_ADDRESS}\", get(sessions::stream))");
        assert!(
            src.replace(['\n', ' '], "")
                .contains(&routed.replace(' ', "")),
            "app() does not route {STREAM_ADDRESS} to sessions::stream"
        );
        let openapi = ApiDoc::openapi();
        let op = openapi
            .paths
            .paths
            .get(STREAM_ADDRESS)
            .and_then(|item| item.get.as_ref())
            .expect("the stream is in the OpenAPI document");
        assert_eq!(op.operation_id.as_deref(), Some("stream_session"));
        let doc = document();
        assert_eq!(doc["channels"][CHANNEL]["address"], STREAM_ADDRESS);
        // Every `{param}` of the address is described, and nothing else.
        let params: Vec<&str> = STREAM_ADDRESS
            .split('{')
            .skip(1)
            .filter_map(|s| s.split_once('}').map(|(p, _)| p))
            .collect();
        let described = doc["channels"][CHANNEL]["parameters"].as_object().unwrap();
        assert_eq!(params.len(), described.len());
        for p in params {
            assert!(described.contains_key(p), "{p}");
        }
    }

    #[test]
    fn examples_are_real_messages() {
        let doc = document();
        let mut seen = 0;
        for (name, message) in doc["components"]["messages"].as_object().unwrap() {
            for example in message["examples"].as_array().into_iter().flatten() {
                let payload = example["payload"].to_string();
                if name == REQUEST_MESSAGE {
                    serde_json::from_str::<StreamRequest>(&payload)
                        .unwrap_or_else(|e| panic!("{name}: {e}: {payload}"));
                } else {
                    let m: StreamMessage = serde_json::from_str(&payload)
                        .unwrap_or_else(|e| panic!("{name}: {e}: {payload}"));
                    let back = serde_json::to_value(&m).unwrap();
                    assert_eq!(back["type"], name.as_str(), "{payload}");
                }
                seen += 1;
            }
        }
        assert!(seen >= 4, "only {seen} examples");
    }

    #[test]
    fn text_is_deterministic_and_round_trips() {
        let yaml = document_yaml();
        assert_eq!(yaml, document_yaml());
        assert!(
            yaml.starts_with("asyncapi: 3.0.0\ninfo:\n"),
            "{}",
            &yaml[..40]
        );
        let back: Value = serde_yaml_ng::from_str(&yaml).unwrap();
        assert_eq!(back, document());
        let json: Value = serde_json::from_str(&document_json()).unwrap();
        assert_eq!(json, document());
    }
}
