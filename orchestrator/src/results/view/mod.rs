//! The 3-D view of a run: `view.html` in the results folder, one self-contained page (three.js
//! and the run's data inside, no network) showing both arms from the recorded joint angles, the
//! scenario's table and patient, the beam, the intended and actual tool paths, a time slider,
//! play/pause, orbit and zoom, and the error and beam-quality curves with a time cursor.
//!
//! `orchestrator run` writes `view-input.json` (the robots' parameters and the scenario text)
//! and then the page; `orchestrator view DIR` writes the page again from `DIR/results.csv` and
//! `DIR/view-input.json` alone.

mod data;
mod frames;
mod input;
mod table;

pub use data::{MAX_CURVE_BUCKETS, MAX_PATH_POINTS, POSITION_TOLERANCE_M};
pub use frames::{FRAMES_PER_SIMULATED_SECOND, LINK_RADIUS_M, MAX_VIEW_FRAMES};
pub use input::{
    MAX_VIEW_ROBOTS, VIEW_INPUT_FILE, ViewInput, ViewRobot, view_input, write_view_input,
};
pub use table::MAX_VIEW_ROWS;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// File name of the page, in the results folder.
pub const VIEW_FILE: &str = "view.html";

/// three.js 0.169.0 (MIT, see assets/three/LICENSE), vendored by scripts/fetch-three.sh.
const THREE_MODULE: &str = include_str!("../../../assets/three/three.module.min.js");
const ORBIT_CONTROLS: &str = include_str!("../../../assets/three/OrbitControls.js");
const VIEW_JS: &str = include_str!("../../../assets/view/view.js");
const VIEW_CSS: &str = include_str!("../../../assets/view/view.css");

/// The import map naming three.js and its orbit controls as data: URLs, so the page's module
/// imports them with no file or network access (computed once per process).
fn import_map() -> &'static str {
    static MAP: OnceLock<String> = OnceLock::new();
    MAP.get_or_init(|| {
        let url = |js: &str| {
            format!(
                "data:text/javascript;base64,{}",
                data::base64(js.as_bytes())
            )
        };
        format!(
            r#"{{"imports":{{"three":"{}","three/addons/controls/OrbitControls.js":"{}"}}}}"#,
            url(THREE_MODULE),
            url(ORBIT_CONTROLS)
        )
    })
}

/// Text safe inside an HTML element.
fn html_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The page for the given data.
fn page(data: &data::PageData) -> Result<String, String> {
    // Inside <script> only "</" could end the element early; JSON allows "<\/".
    let json = serde_json::to_string(data)
        .map_err(|e| e.to_string())?
        .replace("</", "<\\/");
    let title = html_escape(&data.title);
    Ok(format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>{title}: 3-D view</title>
<style>{VIEW_CSS}</style>
<script>
// Every error of the page (also of the module scripts), for the status the tests read.
window.viewErrors = [];
window.addEventListener('error', e => {{ window.viewErrors.push(String(e.message || e)); const s = document.getElementById('view-status'); if (s) s.textContent = JSON.stringify({{ ready: false, errors: window.viewErrors }}); }});
window.addEventListener('unhandledrejection', e => window.viewErrors.push('unhandled rejection: ' + e.reason));
</script>
<script type="importmap">{map}</script>
</head><body>
<div id="layout"><div id="scene"><div id="title"></div><div id="legend"></div></div><div id="side"><div id="notes"></div></div></div>
<div id="bar"><button id="play">play</button><input id="slider" type="range" min="0" value="0"><span id="time"></span>
<label>speed <select id="speed"><option value="0.1">0.1×</option><option value="0.25">0.25×</option><option value="0.5">0.5×</option><option value="1">1×</option><option value="2">2×</option><option value="4">4×</option></select></label></div>
<pre id="view-status">{{"ready": false}}</pre>
<script id="view-data" type="application/json">{json}</script>
<script type="module">{VIEW_JS}</script>
</body></html>
"#,
        map = import_map()
    ))
}

/// Writes `dir/view.html` from `dir/results.csv` and `dir/view-input.json`; returns its path.
pub fn write_view(dir: &Path) -> Result<PathBuf, String> {
    let input = input::read_view_input(dir)?;
    write_view_from(dir, &input)
}

/// Writes `dir/view.html` from `dir/results.csv` and `input`.
pub fn write_view_from(dir: &Path, input: &ViewInput) -> Result<PathBuf, String> {
    let csv = dir.join("results.csv");
    let table = table::Table::read(&csv, |name| data::wanted_column(input, name))?;
    let page_data =
        data::page_data(input, &table).map_err(|e| format!("view of {}: {e}", csv.display()))?;
    let text = page(&page_data)?;
    let path = dir.join(VIEW_FILE);
    std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(path)
}
