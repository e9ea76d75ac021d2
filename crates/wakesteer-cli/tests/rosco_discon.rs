//! `wakesteer serve` against ROSCO's own controller: ROSCO 2.10's DISCON, built with its ZeroMQ
//! client from the `rosco` wheel's sources by `scripts/setup-rosco.sh` (run here; cached in the
//! target dir), driven step by step through its avrSWAP interface as OpenFAST drives it, one
//! library copy per turbine (the Fortran keeps SAVEd state), for the 3-turbine row of
//! configs/rosco-1x3.toml with `Y_ControlMode = 1`, `ZMQ_Mode = 1`, through a wind-direction
//! step from 270° to 274°. A one-line yaw drive integrates ROSCO's yaw-rate command into the
//! nacelle heading, so ROSCO's yaw loop is closed.
//!
//! Checked from ROSCO's own debug output (`*.RO.dbg2`): every turbine's `ZMQ_YawOffset` is the
//! server's reply as its log records it, the wind direction ROSCO computes is the server's, and
//! at the end of each phase each offset is −(the study's table yaw for the measured direction);
//! ROSCO then turns each nacelle to within its deadband of wind + offset.

mod common;
mod serve_support;

use std::collections::HashMap;
use std::ffi::{CString, c_char};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use farm_controller::angle::wrap_180;
use farm_controller::{Conditions, YawTable};
use wakesteer::config::StudyConfig;

const STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/rosco-1x3.toml");
const SETUP: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scripts/setup-rosco.sh");
const DT_S: f64 = 0.1;
const STEP_AT_S: f64 = 100.0;
const END_S: f64 = 250.0;
const WIND_BEFORE_DEG: f64 = 270.0;
const WIND_AFTER_DEG: f64 = 274.0;
const DEADBAND_DEG: f64 = 1.0;

/// The target dir this test binary runs from (`<target>/release/deps/<test>`).
fn target_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    exe.ancestors().nth(3).expect("target dir").to_path_buf()
}

/// ROSCO's DISCON with its ZeroMQ client: found in the target dir, or built there (the script
/// installs gfortran, cmake, pkg-config and libzmq3-dev where they are missing).
fn rosco_library() -> PathBuf {
    let out = target_dir().join("rosco");
    let started = Instant::now();
    let run = Command::new("bash")
        .arg(SETUP)
        .arg(&out)
        .output()
        .expect("running scripts/setup-rosco.sh");
    assert!(
        run.status.success(),
        "scripts/setup-rosco.sh failed:\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let stdout = String::from_utf8_lossy(&run.stdout);
    let lib = PathBuf::from(stdout.lines().last().expect("library path").trim());
    eprintln!(
        "ROSCO library {} ready in {:.1} s",
        lib.display(),
        started.elapsed().as_secs_f64()
    );
    lib
}

/// DISCON.IN from ROSCO's NREL 5 MW example with `keys` set (the value before `! KEY`).
fn discon_in(template: &str, keys: &[(&str, String)]) -> String {
    let mut lines: Vec<String> = template.lines().map(str::to_string).collect();
    for (key, value) in keys {
        let line = lines
            .iter_mut()
            .find(|l| {
                l.split_once('!')
                    .is_some_and(|(_, c)| c.split_whitespace().next() == Some(key))
            })
            .unwrap_or_else(|| panic!("DISCON.IN has no {key}"));
        let comment = line.split_once('!').unwrap().1.to_string();
        *line = format!("{value:<20} !{comment}");
    }
    lines.join("\n") + "\n"
}

type DisconFn = unsafe extern "C" fn(*mut f32, *mut i32, *const c_char, *const c_char, *mut c_char);

/// One turbine's controller: its own copy of the library, its avrSWAP, and a plant of constant
/// speeds with a yaw drive that follows the commanded yaw rate.
struct Turbine {
    _lib: libloading::Library,
    discon: DisconFn,
    avr: Vec<f32>,
    infile: CString,
    outname: CString,
    msg: Vec<u8>,
    heading_deg: f64,
}

impl Turbine {
    fn new(lib: &Path, infile: &Path, outname: &Path) -> Self {
        // SAFETY: ROSCO's DISCON, loaded from a private copy so that its SAVEd state is this
        // turbine's; the symbol has the Bladed-style signature above.
        let (lib, discon) = unsafe {
            let lib = libloading::Library::new(lib).expect("loading libdiscon.so");
            let f: DisconFn = *lib.get(b"DISCON\0").expect("DISCON symbol");
            (lib, f)
        };
        let infile = CString::new(infile.to_str().unwrap()).unwrap();
        let outname = CString::new(outname.to_str().unwrap()).unwrap();
        let mut avr = vec![0f32; 500];
        avr[48] = 1000.0; // avcMSG size
        avr[49] = infile.as_bytes().len() as f32;
        avr[50] = outname.as_bytes().len() as f32;
        avr[51] = 1000.0;
        avr[60] = 3.0; // blades
        Self {
            _lib: lib,
            discon,
            avr,
            infile,
            outname,
            msg: vec![0u8; 1001],
            heading_deg: WIND_BEFORE_DEG,
        }
    }

    /// One DISCON call at `time_s` with the wind from `wind_deg` (compass); returns aviFAIL.
    fn call(&mut self, i_status: f32, time_s: f64, wind_deg: f64) -> i32 {
        let rot_speed = 0.96f32; // rad/s, ~9.2 rpm at 8 m/s
        let gen_speed = 97.0 * rot_speed;
        let torque = self.avr[46].max(0.0);
        let vane_deg = wrap_180(wind_deg - self.heading_deg);
        let a = &mut self.avr;
        a[0] = i_status;
        a[1] = time_s as f32;
        a[2] = DT_S as f32;
        a[14] = gen_speed * torque * 0.944;
        a[19] = gen_speed;
        a[20] = rot_speed;
        a[22] = torque;
        a[23] = vane_deg.to_radians() as f32;
        a[26] = 8.0;
        a[36] = self.heading_deg.to_radians() as f32;
        let mut fail = 0i32;
        // SAFETY: avrSWAP has 500 entries (ROSCO reads up to index ~160 and the message sizes
        // it is told), the strings are NUL-terminated and as long as avrSWAP(50..51) say.
        unsafe {
            (self.discon)(
                a.as_mut_ptr(),
                &mut fail,
                self.infile.as_ptr(),
                self.outname.as_ptr(),
                self.msg.as_mut_ptr().cast(),
            );
        }
        // The yaw drive: the commanded rate (rad/s) over one step.
        self.heading_deg += (self.avr[47] as f64).to_degrees() * DT_S;
        fail
    }

    fn message(&self) -> String {
        let end = self
            .msg
            .iter()
            .position(|&b| b == 0)
            .unwrap_or(self.msg.len());
        String::from_utf8_lossy(&self.msg[..end]).trim().to_string()
    }
}

/// ROSCO's `*.RO.dbg2`: the column names and the rows of numbers.
fn read_dbg2(path: &Path) -> (HashMap<String, usize>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut columns = HashMap::new();
    let mut rows = Vec::new();
    for line in text.lines() {
        let tokens: Vec<&str> = line.split_whitespace().collect();
        if tokens.first() == Some(&"Time") && columns.is_empty() {
            for (i, name) in tokens.iter().enumerate() {
                columns.entry(name.to_string()).or_insert(i);
            }
        } else if !columns.is_empty()
            && let Ok(values) = tokens
                .iter()
                .map(|t| t.parse::<f64>())
                .collect::<Result<Vec<_>, _>>()
            && !values.is_empty()
        {
            rows.push(values);
        }
    }
    assert!(!columns.is_empty(), "{}: no header", path.display());
    (columns, rows)
}

#[test]
fn rosco_discon_gets_the_feedforward_for_the_measured_direction() {
    let lib = rosco_library();
    let rosco_dir = lib.parent().unwrap().parent().unwrap();
    let template = std::fs::read_to_string(rosco_dir.join("NREL-5MW/DISCON.IN")).unwrap();
    let perf = rosco_dir.join("NREL-5MW/Cp_Ct_Cq.NREL5MW.txt");
    let dir = common::empty_dir("rosco-discon");
    let log = dir.join("exchanges.csv");

    let serve_support::Serve {
        child: server,
        endpoint,
        stderr: stderr_rest,
    } = serve_support::spawn(common::BIN, STUDY, "ffs", &log);

    let n = 3;
    let started = Instant::now();
    let mut turbines: Vec<Turbine> = (1..=n)
        .map(|id| {
            let tdir = dir.join(format!("T{id}"));
            std::fs::create_dir_all(&tdir).unwrap();
            let copy = tdir.join("libdiscon.so");
            std::fs::copy(&lib, &copy).unwrap();
            let infile = tdir.join("DISCON.IN");
            let keys = [
                ("LoggingLevel", "2".to_string()),
                ("DT_Out", "0".to_string()),
                ("Y_ControlMode", "1".to_string()),
                ("ZMQ_Mode", "1".to_string()),
                ("ZMQ_CommAddress", format!("\"{endpoint}\"")),
                ("ZMQ_UpdatePeriod", "1.0".to_string()),
                ("ZMQ_ID", id.to_string()),
                ("PerfFileName", format!("\"{}\"", perf.display())),
                ("Y_uSwitch", "0.0".to_string()),
                ("Y_ErrThresh", format!("{DEADBAND_DEG} {DEADBAND_DEG}")),
            ];
            std::fs::write(&infile, discon_in(&template, &keys)).unwrap();
            Turbine::new(&copy, &infile, &tdir.join("rosco.sim"))
        })
        .collect();
    let steps = (END_S / DT_S).round() as usize;
    for i in 0..=steps {
        let time_s = i as f64 * DT_S;
        let wind = if time_s < STEP_AT_S {
            WIND_BEFORE_DEG
        } else {
            WIND_AFTER_DEG
        };
        let status = match i {
            0 => 0.0,
            _ if i == steps => -1.0,
            _ => 1.0,
        };
        for t in &mut turbines {
            let fail = t.call(status, time_s, wind);
            assert!(fail >= 0, "DISCON failed at {time_s} s: {}", t.message());
        }
    }
    let drive_s = started.elapsed().as_secs_f64();
    let out = server.wait_with_output().expect("server exit");
    let err = stderr_rest.join().unwrap();
    assert!(out.status.success(), "stderr: {err}");
    assert!(!err.contains("replied with the defaults"), "{err}");
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(summary["stop"], "all turbines sent iStatus -1", "{summary}");
    // One exchange per ZMQ_UpdatePeriod (1 s) from t = 0, the last call (at END_S) among them.
    let per_turbine = END_S as u64 + 1;
    assert_eq!(summary["exchanges"], per_turbine * n as u64, "{summary}");

    // The study's table, as the server scheduled it.
    let study = StudyConfig::from_path(STUDY).unwrap();
    let floris = wakesteer::feedforward::table(&study, &|_, _| {}).unwrap();
    let table = YawTable::from_json_str(&floris.to_json_string().unwrap()).unwrap();
    let c = &study.controller;
    // The server's lookup: never across a branch switch, held `branch_hysteresis_deg` past it
    // (farm-controller's `interpolate_on_branch_into`; `state` None = a fresh lookup).
    let hysteresis_deg = c.branch_hysteresis_deg.unwrap_or(1.0);
    let offsets_on_branch = |direction_deg: f64, state: &mut farm_controller::BranchState| {
        let (mut yaw, mut wake) = (vec![0.0; n], vec![0.0; n]);
        let conditions = Conditions {
            wind_direction_deg: direction_deg,
            wind_speed_mps: 8.0,
            turbulence_intensity: study.flow().turbulence_intensity,
        };
        table.interpolate_on_branch_into(
            &conditions,
            Default::default(),
            hysteresis_deg,
            state,
            &mut yaw,
            &mut wake,
        );
        yaw.iter()
            .map(|y| -y.clamp(c.yaw_min_deg, c.yaw_max_deg))
            .collect::<Vec<_>>()
    };
    let offsets_for =
        |direction_deg: f64| offsets_on_branch(direction_deg, &mut Default::default());
    let (before, after) = (offsets_for(WIND_BEFORE_DEG), offsets_for(WIND_AFTER_DEG));
    eprintln!("feedforward offsets: {before:?} deg at 270 deg, {after:?} deg at 274 deg");
    assert!(
        before.iter().zip(&after).any(|(b, a)| (b - a).abs() > 1.0),
        "the step must change the feedforward: {before:?} vs {after:?}"
    );

    // The server's log, by turbine and time.
    let mut reader = csv::Reader::from_path(&log).unwrap();
    let headers = reader.headers().unwrap().clone();
    let col = |name| headers.iter().position(|h| h == name).unwrap();
    let (c_id, c_time, c_offset) = (col("zmq_id"), col("time_s"), col("yaw_offset_deg"));
    let (c_wind, c_sched, c_cmd) = (
        col("wind_direction_deg"),
        col("scheduled_direction_deg"),
        col("command_time_s"),
    );
    let rows: Vec<Vec<f64>> = reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            r.iter().map(|v| v.parse().unwrap_or(f64::NAN)).collect()
        })
        .collect();
    let mut states = vec![farm_controller::BranchState::default(); n];
    for r in &rows {
        // The feedforward the reply carries is the table's for the direction it was scheduled
        // on, one update (1 s) late, on the branch the lookup holds.
        if r[c_time] >= 1.0 && r[c_time] < END_S {
            assert!((r[c_cmd] - (r[c_time] - 1.0)).abs() < 1e-6, "{r:?}");
            let k = r[c_id] as usize - 1;
            let want = offsets_on_branch(r[c_sched], &mut states[k])[k];
            assert!((r[c_offset] - want).abs() < 1e-6, "{r:?} vs {want}");
        }
    }

    for (k, t) in turbines.iter().enumerate() {
        let id = k + 1;
        let (cols, dbg) = read_dbg2(&dir.join(format!("T{id}/rosco.RO.dbg2")));
        let at = |name: &str| {
            *cols
                .get(name)
                .unwrap_or_else(|| panic!("dbg2 has no {name}"))
        };
        let (d_time, d_off, d_wind, d_id) =
            (at("Time"), at("ZMQ_YawOffset"), at("WindDir"), at("ZMQ_ID"));
        assert!(dbg.iter().all(|r| r[d_id] == id as f64));
        let dbg_at = |time_s: f64| {
            dbg.iter()
                .find(|r| (r[d_time] - time_s).abs() < 1e-3)
                .unwrap_or_else(|| panic!("T{id}: no dbg2 row at {time_s} s"))
        };
        let mine: Vec<&Vec<f64>> = rows.iter().filter(|r| r[c_id] == id as f64).collect();
        assert_eq!(mine.len() as u64, per_turbine);
        for r in &mine {
            if r[c_time] >= END_S {
                continue; // the last call: ROSCO writes no debug row after it
            }
            let d = dbg_at(r[c_time]);
            // What ROSCO received is what the server logged (dbg2 keeps 6 digits)...
            assert!(
                (d[d_off] - r[c_offset]).abs() < 1e-3,
                "T{id} at {} s: ROSCO ZMQ_YawOffset {} vs server {}",
                r[c_time],
                d[d_off],
                r[c_offset]
            );
            // ...and ROSCO's WindDir = NacHeading + NacVane is the server's wind direction.
            assert!(
                wrap_180(d[d_wind] - r[c_wind]).abs() < 1e-3,
                "T{id} at {} s: ROSCO WindDir {} vs server {}",
                r[c_time],
                d[d_wind],
                r[c_wind]
            );
        }
        // At the end of each phase the offset ROSCO holds is the feedforward for the direction
        // it measures (WindDir = NacHeading + NacVane; avrSWAP's f32 puts it ~1e-5 deg off the
        // nominal direction, which the table's slope near 270 deg turns into ~1e-3 deg of yaw).
        for (time_s, nominal) in [(STEP_AT_S - 1.0, &before), (END_S - 1.0, &after)] {
            let d = dbg_at(time_s);
            let measured = d[d_wind].rem_euclid(360.0);
            let want = offsets_for(measured)[k];
            assert!(
                (d[d_off] - want).abs() < 1e-2 && (d[d_off] - nominal[k]).abs() < 5e-2,
                "T{id} at {time_s} s: ROSCO ZMQ_YawOffset {} vs feedforward {want} for the measured \
                 {measured} deg (nominal {})",
                d[d_off],
                nominal[k]
            );
        }
        let (held_before, held_after) =
            (dbg_at(STEP_AT_S - 1.0)[d_off], dbg_at(END_S - 1.0)[d_off]);
        // ROSCO's yaw loop put the nacelle within its deadband of wind + offset.
        let target = WIND_AFTER_DEG + after[k];
        assert!(
            wrap_180(t.heading_deg - target).abs() <= DEADBAND_DEG + 0.1,
            "T{id}: heading {} vs target {target}",
            t.heading_deg
        );
        eprintln!(
            "T{id}: ZMQ_YawOffset {held_before:+.3} deg at 270 deg, {held_after:+.3} deg at 274 deg; \
             nacelle heading {:.2} deg",
            t.heading_deg
        );
    }
    eprintln!(
        "3 ROSCO DISCONs, {} calls each, {} ZeroMQ exchanges in {drive_s:.2} s; server handling \
         median {:.1} us, p99 {:.1} us",
        steps + 1,
        summary["exchanges"],
        summary["handling_median_us"].as_f64().unwrap(),
        summary["handling_p99_us"].as_f64().unwrap()
    );
}
