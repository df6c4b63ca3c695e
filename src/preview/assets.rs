//! The files the page is made of, embedded in the binary: one table of route, content type
//! and bytes. three.js 0.182.0 (npm package `three`, the version `.ci/package-lock.json`
//! pins; MIT licence in `assets/vendor/three/LICENSE`) is vendored under `assets/vendor/`
//! with only the modules the page imports.

/// One embedded file.
#[derive(Debug, Clone, Copy)]
pub struct Asset {
    /// Its URL path.
    pub route: &'static str,
    /// Its `Content-Type`.
    pub content_type: &'static str,
    /// Its bytes.
    pub bytes: &'static [u8],
}

const JS: &str = "text/javascript; charset=utf-8";

/// The asset at `route`, whose file is `assets/` + `route`.
macro_rules! served {
    ($content_type:expr, $route:literal) => {
        Asset {
            route: $route,
            content_type: $content_type,
            bytes: include_bytes!(concat!("assets", $route)),
        }
    };
}

/// Every embedded file the server answers with.
pub const ASSETS: &[Asset] = &[
    Asset {
        route: "/",
        content_type: "text/html; charset=utf-8",
        bytes: include_bytes!("assets/index.html"),
    },
    served!(JS, "/app.js"),
    served!("text/css; charset=utf-8", "/style.css"),
    served!(JS, "/vendor/three/build/three.module.min.js"),
    served!(JS, "/vendor/three/build/three.core.min.js"),
    served!(JS, "/vendor/three/examples/jsm/loaders/GLTFLoader.js"),
    served!(JS, "/vendor/three/examples/jsm/controls/OrbitControls.js"),
    served!(
        JS,
        "/vendor/three/examples/jsm/utils/BufferGeometryUtils.js"
    ),
    served!("text/plain; charset=utf-8", "/vendor/three/LICENSE"),
];

/// The embedded file at `route`.
#[must_use]
pub fn asset(route: &str) -> Option<&'static Asset> {
    ASSETS.iter().find(|a| a.route == route)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The vendored build is the version the lock file pins.
    #[test]
    fn vendored_three_is_the_pinned_version() {
        let lock = include_str!("../../.ci/package-lock.json");
        let lock: serde_json::Value = serde_json::from_str(lock).unwrap();
        let version = lock["packages"]["node_modules/three"]["version"]
            .as_str()
            .unwrap();
        let revision = version.split('.').nth(1).unwrap();
        let core = std::str::from_utf8(
            asset("/vendor/three/build/three.core.min.js")
                .unwrap()
                .bytes,
        )
        .unwrap();
        assert!(
            core.contains(&format!("const t=\"{revision}\"")),
            "three {version}"
        );
        assert_eq!(version, "0.182.0");
    }

    /// The `./` and `../` specifiers after each `from` in `text`.
    fn relative_imports(text: &str) -> Vec<&str> {
        let mut out = Vec::new();
        for (i, _) in text.match_indices("from") {
            let rest = text[i + 4..].trim_start();
            let Some(q) = rest.chars().next().filter(|c| *c == '"' || *c == '\'') else {
                continue;
            };
            if let Some(end) = rest[1..].find(q) {
                let spec = &rest[1..=end];
                if spec.starts_with("./") || spec.starts_with("../") {
                    out.push(spec);
                }
            }
        }
        out
    }

    /// Every module the page or a vendored module imports by path is embedded.
    #[test]
    fn every_relative_import_is_served() {
        for a in ASSETS.iter().filter(|a| a.content_type == JS) {
            let text = std::str::from_utf8(a.bytes).unwrap();
            for spec in relative_imports(text) {
                let base = a.route.rsplit_once('/').unwrap().0;
                let mut parts: Vec<&str> = base.split('/').collect();
                for seg in spec.split('/') {
                    match seg {
                        "." => {}
                        ".." => {
                            parts.pop();
                        }
                        s => parts.push(s),
                    }
                }
                let route = parts.join("/");
                assert!(
                    asset(&route).is_some(),
                    "{} imports {spec}: {route} not embedded",
                    a.route
                );
            }
        }
    }
}
