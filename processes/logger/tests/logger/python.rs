//! The segments open directly in pyarrow, pandas and polars, with the
//! column types and bits the logger wrote.
//!
//! Needs `python3` with pyarrow (`pip install pyarrow pandas polars`). The
//! test prints why and returns when python3 or pyarrow is missing; pandas
//! and polars are each checked when installed and reported when not. Run it
//! alone with
//! `cargo test --release -p savgs-logger --test logger python -- --nocapture`.

use std::process::Command;

use savgs_ipc_types::{DriveSample, Header, PlantSample, SenderId};
use savgs_logger::Log;
use serde_json::Value as Json;

use crate::common::{config, plant, TempDir};

const SCRIPT: &str = r#"
import glob, json, struct, sys
import pyarrow.parquet as pq
d = sys.argv[1]
def bits(xs):
    return [struct.unpack('<Q', struct.pack('<d', x))[0] for x in xs]
out = {"missing": []}
files = sorted(glob.glob(d + "/plant/*.parquet"))
t = pq.read_table(files[0]).schema
out["pyarrow_types"] = {n: str(t.field(n).type) for n in ["step", "pitch_rad", "link_drive_fl", "send_time_ns"]}
out["pyarrow_deterministic"] = t.field("send_time_ns").metadata[b"savgs.deterministic"].decode()
import pyarrow as pa
tab = pa.concat_tables([pq.read_table(f) for f in files])
out["pyarrow"] = {"steps": tab.column("step").to_pylist(), "pitch_bits": bits(tab.column("pitch_rad").to_pylist())}
md = pq.ParquetFile(files[0]).metadata.row_group(0)
names = [md.column(i).path_in_schema for i in range(md.num_columns)]
st = md.column(names.index("step")).statistics
out["step_stats"] = [st.min, st.max] if st is not None and st.has_min_max else None
dr = pq.read_table(sorted(glob.glob(d + "/drive-FL/*.parquet"))[0])
out["pyarrow_bool"] = str(dr.schema.field("limit_power").type)
try:
    import pandas as pd
    df = pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)
    # A stream's directory reads as one dataset, even while a segment is open.
    out["pandas_dir_rows"] = len(pd.read_parquet(d + "/plant"))
    out["pandas"] = {"steps": [int(s) for s in df["step"]], "pitch_bits": bits(df["pitch_rad"].tolist()),
                     "dtypes": {c: str(df[c].dtype) for c in ["step", "pitch_rad", "link_drive_fl"]},
                     "bool": str(pd.read_parquet(sorted(glob.glob(d + "/drive-FL/*.parquet"))[0])["limit_power"].dtype)}
except ImportError as e:
    out["missing"].append("pandas: " + str(e))
try:
    import polars as pl
    df = pl.read_parquet(d + "/plant/*.parquet")
    out["polars_dir_rows"] = len(pl.read_parquet(d + "/plant"))
    out["polars"] = {"steps": df["step"].to_list(), "pitch_bits": bits(df["pitch_rad"].to_list()),
                     "dtypes": {c: str(df[c].dtype) for c in ["step", "pitch_rad", "link_drive_fl"]}}
except ImportError as e:
    out["missing"].append("polars: " + str(e))
print(json.dumps(out))
"#;

fn python_with_pyarrow() -> Result<(), String> {
    match Command::new("python3").args(["-c", "import pyarrow"]).output() {
        Err(e) => Err(format!("python3 not runnable: {e}")),
        Ok(o) if !o.status.success() => Err(format!("python3 has no pyarrow: {}", String::from_utf8_lossy(&o.stderr).trim())),
        Ok(_) => Ok(()),
    }
}

#[test]
fn segments_open_in_pyarrow_pandas_and_polars() {
    if let Err(why) = python_with_pyarrow() {
        println!("SKIPPED segments_open_in_pyarrow_pandas_and_polars: {why} (pip install pyarrow pandas polars)");
        return;
    }
    let tmp = TempDir::new("python");
    {
        // Left unfinished on purpose: a killed log's open segment must not
        // disturb a reader of the stream's directory or of `*.parquet`.
        let mut log = Log::open(tmp.path(), config(1000, Some(3000), 1)).unwrap();
        let p = log.add::<PlantSample>("plant").unwrap();
        let d = log.add::<DriveSample>("drive-FL").unwrap();
        for step in 0..2500 {
            log.append(p, &plant(step)).unwrap();
            let mut ds = DriveSample { header: Header::new(SenderId::DriveFL, 1, step, 0.0), ..Default::default() };
            ds.limit_flags = (step % 32) as u32;
            log.append(d, &ds).unwrap();
        }
    }
    let out = Command::new("python3").args(["-c", SCRIPT]).arg(tmp.path()).output().unwrap();
    assert!(out.status.success(), "python failed: {}", String::from_utf8_lossy(&out.stderr));
    let v: Json = serde_json::from_slice(&out.stdout).unwrap();
    for m in v["missing"].as_array().unwrap() {
        println!("not checked: {}", m.as_str().unwrap_or_default());
    }
    assert_eq!(v["pyarrow_types"]["step"], "uint64");
    assert_eq!(v["pyarrow_types"]["pitch_rad"], "double");
    assert_eq!(v["pyarrow_types"]["link_drive_fl"], "uint32");
    assert_eq!(v["pyarrow_deterministic"], "false");
    assert_eq!(v["pyarrow_bool"], "bool");
    // The step column carries min/max statistics (for step-range pushdown).
    assert_eq!(v["step_stats"], serde_json::json!([0, 999]));
    let want_steps: Vec<u64> = (0..2000).collect();
    let want_bits: Vec<u64> = want_steps.iter().map(|s| plant(*s).chassis.pitch_rad.to_bits()).collect();
    for reader in ["pyarrow", "pandas", "polars"] {
        let r = &v[reader];
        if r.is_null() {
            continue;
        }
        let steps: Vec<u64> = r["steps"].as_array().unwrap().iter().map(|x| x.as_u64().unwrap()).collect();
        let bits: Vec<u64> = r["pitch_bits"].as_array().unwrap().iter().map(|x| x.as_u64().unwrap()).collect();
        assert_eq!(steps, want_steps, "{reader}: steps");
        assert_eq!(bits, want_bits, "{reader}: pitch_rad bits");
    }
    if !v["pandas"].is_null() {
        assert_eq!(v["pandas"]["dtypes"]["step"], "uint64");
        assert_eq!(v["pandas"]["dtypes"]["pitch_rad"], "float64");
        assert_eq!(v["pandas"]["dtypes"]["link_drive_fl"], "uint32");
        assert_eq!(v["pandas"]["bool"], "bool");
        assert_eq!(v["pandas_dir_rows"], 2000);
    }
    if !v["polars"].is_null() {
        assert_eq!(v["polars"]["dtypes"]["step"], "UInt64");
        assert_eq!(v["polars"]["dtypes"]["pitch_rad"], "Float64");
        assert_eq!(v["polars"]["dtypes"]["link_drive_fl"], "UInt32");
        assert_eq!(v["polars_dir_rows"], 2000);
    }
}
