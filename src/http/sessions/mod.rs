//! Planning sessions over HTTP: the edge between [`crate::session`] and the
//! wire.
//!
//! - `store`: the in-memory store (ids, owners, idle expiry, the session
//!   and update-rate limits) and the per-session plan channel;
//! - `handlers`: the thin handlers of `/v1/sessions`;
//! - `stream`: the WebSocket loop of `/v1/sessions/{id}/stream`;
//! - `improve`: the background improvements after a re-plan;
//! - [`dto`]: domain plans and errors to the wire types of
//!   [`crate::api::session`].
//!
//! Sessions live in this process's memory only: behind several replicas a
//! client must reach the replica that created its session (the ingress
//! hashes on the client's `X-Session-Key`, see `docker/README.md`), and
//! after a restart its id answers 404 (create a new one).
//! With auth on, a session is visible only to the API key that created it;
//! other keys get 404, as for an unknown id.

pub mod dto;
pub(super) mod handlers;
mod improve;
mod store;
pub(super) mod stream;

pub use handlers::{create, delete, get, update};
pub use store::{Admission, Owner, SessionHandle, SessionLimits, SessionStore};
pub use stream::stream;
