//! The interactive API page at `/docs`: Swagger UI, vendored from the npm
//! package `swagger-ui-dist` (see `assets/swagger-ui/README.md`) and served
//! from the binary, so the page needs no internet access.

use axum::http::header;
use axum::response::{IntoResponse, Response};

/// The `/docs` page: loads the two assets below and points at
/// `/openapi.json`. No external URLs.
pub const INDEX_HTML: &[u8] = br##"<!doctype html>
<html lang="en">
<head>
  <meta charset="utf-8">
  <meta name="viewport" content="width=device-width, initial-scale=1">
  <title>rrtformer API</title>
  <link rel="icon" href="data:,">
  <link rel="stylesheet" href="/docs/swagger-ui.css">
</head>
<body>
  <div id="swagger-ui"></div>
  <script src="/docs/swagger-ui-bundle.js"></script>
  <script>
    window.addEventListener("load", function () {
      window.ui = SwaggerUIBundle({
        url: "/openapi.json",
        dom_id: "#swagger-ui",
        deepLinking: true,
        validatorUrl: null,
        tryItOutEnabled: true
      });
    });
  </script>
</body>
</html>
"##;

/// `swagger-ui-dist`'s `swagger-ui-bundle.js`.
pub const SWAGGER_UI_BUNDLE_JS: &[u8] =
    include_bytes!("../../assets/swagger-ui/swagger-ui-bundle.js");

/// `swagger-ui-dist`'s `swagger-ui.css`.
pub const SWAGGER_UI_CSS: &[u8] = include_bytes!("../../assets/swagger-ui/swagger-ui.css");

/// A static response with `content_type`; cacheable for an hour (the
/// assets change only with the binary).
pub fn asset(body: &'static [u8], content_type: &'static str) -> Response {
    (
        [
            (header::CONTENT_TYPE, content_type),
            (header::CACHE_CONTROL, "public, max-age=3600"),
        ],
        body,
    )
        .into_response()
}

#[cfg(test)]
mod tests {
    use axum::body::Body;
    use axum::http::{header, Request, StatusCode};
    use tower::ServiceExt;

    use crate::http::config::Config;
    use crate::http::{app, openapi, AppState};

    async fn get(config: Config, path: &str) -> (StatusCode, String, Vec<u8>) {
        let resp = app(AppState::new(config))
            .oneshot(Request::get(path).body(Body::empty()).unwrap())
            .await
            .unwrap();
        let status = resp.status();
        let content_type = resp
            .headers()
            .get(header::CONTENT_TYPE)
            .map(|v| v.to_str().unwrap().to_string())
            .unwrap_or_default();
        let body = axum::body::to_bytes(resp.into_body(), usize::MAX)
            .await
            .unwrap();
        (status, content_type, body.to_vec())
    }

    fn one_worker() -> Config {
        Config {
            workers: 1,
            ..Config::default()
        }
    }

    #[tokio::test]
    async fn openapi_json_is_the_generated_document() {
        let (status, content_type, body) = get(one_worker(), "/openapi.json").await;
        assert_eq!(status, StatusCode::OK);
        assert_eq!(content_type, "application/json");
        assert_eq!(body, openapi::document_json().as_bytes());
        let served: serde_json::Value = serde_json::from_slice(&body).unwrap();
        assert_eq!(served, openapi::document_value());
    }

    #[tokio::test]
    async fn docs_page_loads_only_local_assets() {
        let (status, content_type, body) = get(one_worker(), "/docs").await;
        assert_eq!(status, StatusCode::OK);
        assert!(content_type.starts_with("text/html"), "{content_type}");
        let html = String::from_utf8(body).unwrap();
        assert!(
            !html.contains("http://") && !html.contains("https://"),
            "{html}"
        );
        assert!(html.contains(r#"<script src="/docs/swagger-ui-bundle.js">"#));
        assert!(html.contains(r#"href="/docs/swagger-ui.css""#));
        assert!(html.contains(r#"url: "/openapi.json""#));

        for (path, expected, bytes) in [
            (
                "/docs/swagger-ui-bundle.js",
                "text/javascript",
                super::SWAGGER_UI_BUNDLE_JS,
            ),
            ("/docs/swagger-ui.css", "text/css", super::SWAGGER_UI_CSS),
        ] {
            let (status, content_type, body) = get(one_worker(), path).await;
            assert_eq!(status, StatusCode::OK, "{path}");
            assert!(content_type.starts_with(expected), "{path}: {content_type}");
            assert_eq!(body, bytes, "{path}");
        }
        let (status, content_type, _) = get(one_worker(), "/docs/nope.js").await;
        assert_eq!(status, StatusCode::NOT_FOUND);
        assert_eq!(content_type, "application/problem+json");
    }

    #[tokio::test]
    async fn docs_and_spec_stay_open_when_auth_is_on() {
        let with_keys = || Config {
            api_keys: vec!["an-api-key-of-24-chars!".into()],
            ..one_worker()
        };
        for path in [
            "/openapi.json",
            "/docs",
            "/docs/swagger-ui-bundle.js",
            "/docs/swagger-ui.css",
        ] {
            assert_eq!(get(with_keys(), path).await.0, StatusCode::OK, "{path}");
        }
        assert_eq!(
            get(with_keys(), "/v1/planners").await.0,
            StatusCode::UNAUTHORIZED
        );
        // Without "/docs" in auth_exempt, its assets need the key too.
        let closed = Config {
            auth_exempt: vec!["/openapi.json".into()],
            ..with_keys()
        };
        assert_eq!(
            get(closed, "/docs/swagger-ui.css").await.0,
            StatusCode::UNAUTHORIZED
        );
    }
}
