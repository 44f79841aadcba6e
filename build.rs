//! Packs the drive cycles of `data/cycles/*.csv` (`t_s,v_mps` at 1 Hz from t = 0, the source
//! of truth with its attribution in `data/SOURCES.md`) into `$OUT_DIR/<name>.bin` for
//! `sim::drive_cycle`: one little-endian i16 per sample, the first the speed and the others
//! the change of speed since the previous sample, in mm/s. Speeds are thus rounded to 1 mm/s
//! (the traces are given to 0.1 mph or 0.1 km/h, 28–45 mm/s), and the five cycles take 11 KB
//! instead of 87 KB of CSV in the wasm binary. A cycle that is not 1 Hz from 0, or whose speed
//! or step does not fit in an i16, fails the build. It also writes `$OUT_DIR/cycles.rs`, which
//! `sim::loggen` includes: `CYCLE_NAMES` and the (name, bytes) table, so [`CYCLES`] here is
//! the one list of embedded cycles.
use std::{env, fs, path::Path};

const CYCLES: [&str; 5] = ["udds", "hwfet", "nedc", "us06", "wltc_class3b"];

fn main() {
    let out = env::var("OUT_DIR").expect("OUT_DIR");
    for name in CYCLES {
        let src = format!("data/cycles/{name}.csv");
        println!("cargo:rerun-if-changed={src}");
        let text = fs::read_to_string(&src).unwrap_or_else(|e| panic!("{src}: {e}"));
        let mut bytes = vec![];
        let mut prev = 0i64;
        for (k, line) in text
            .lines()
            .skip(1)
            .filter(|l| !l.trim().is_empty())
            .enumerate()
        {
            let mut it = line.split(',');
            let t: f64 = it.next().unwrap().trim().parse().unwrap();
            let v: f64 = it.next().unwrap().trim().parse().unwrap();
            assert!(t == k as f64, "{src} line {}: t = {t}, expected {k}", k + 2);
            let mm = (v * 1000.0).round() as i64;
            let step = i16::try_from(mm - prev)
                .unwrap_or_else(|_| panic!("{src} line {}: step out of range", k + 2));
            bytes.extend_from_slice(&step.to_le_bytes());
            prev = mm;
        }
        fs::write(Path::new(&out).join(format!("{name}.bin")), bytes).unwrap();
    }
    let n = CYCLES.len();
    let names: Vec<String> = CYCLES.iter().map(|c| format!("{c:?}")).collect();
    let table: Vec<String> = CYCLES
        .iter()
        .map(|c| format!("({c:?}, include_bytes!(concat!(env!(\"OUT_DIR\"), \"/{c}.bin\")))"))
        .collect();
    let code = format!(
        "/// Names of the embedded drive cycles.\n\
         pub const CYCLE_NAMES: [&str; {n}] = [{}];\n\
         /// The packed cycles of `build.rs` by name: i16 LE, the first speed then its steps, in mm/s, at 1 Hz.\n\
         const EMBEDDED: [(&str, &[u8]); {n}] = [{}];\n",
        names.join(", "),
        table.join(", ")
    );
    fs::write(Path::new(&out).join("cycles.rs"), code).unwrap();
    println!("cargo:rerun-if-changed=build.rs");
}
