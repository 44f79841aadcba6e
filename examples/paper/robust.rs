//! `robust`: the section 4 study (paper table extraTimeConst) with the paper's values beside ours.

use ecodrive::robust::{robustness_study, StudyOptions};

/// Runs the study with the default settings and returns `{study, rows, settings}` as JSON.
pub fn run() -> serde_json::Value {
    let opts = StudyOptions::default();
    let t0 = web_time::Instant::now();
    match robustness_study(&opts) {
        Ok(study) => serde_json::json!({
            "study": "robust",
            "paperSection": "4, table extraTimeConst",
            "rows": study.rows,
            "settings": study.settings,
            "seconds": t0.elapsed().as_secs_f64(),
        }),
        Err(e) => {
            serde_json::json!({ "study": "robust", "error": e.to_string(), "code": e.code() })
        }
    }
}
