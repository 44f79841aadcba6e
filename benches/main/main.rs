//! Native benchmarks (`make bench`): prints one JSON object with timings.
//! `make bench` also runs `benches/node.mjs` (the same cases through pkg in Node).

mod fit;
mod plan;
mod track;

fn main() {
    let which = std::env::args().skip(1).find(|a| !a.starts_with('-'));
    let mut out = serde_json::Map::new();
    let want = |name: &str| which.as_deref().is_none_or(|w| w == name);
    if want("fit") {
        out.insert("fit".into(), fit::run());
    }
    if want("plan") {
        out.insert("plan".into(), plan::run());
    }
    if want("track") {
        out.insert("track".into(), track::run());
    }
    println!(
        "{}",
        serde_json::to_string_pretty(&serde_json::Value::Object(out)).unwrap_or_default()
    );
}
