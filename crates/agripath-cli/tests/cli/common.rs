//! What every test of the binary shares: running it, reading what it prints, small files.

use std::path::Path;
use std::process::Output;

use assert_cmd::Command;
use serde_json::Value;

pub fn agripath(args: &[&str]) -> Output {
    let (sub, rest) = args.split_first().expect("a subcommand");
    cmd(sub).args(rest).output()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn plan_json(args: &[&str]) -> Value {
    let mut all = vec!["plan", "--format", "json"];
    all.extend_from_slice(args);
    let o = agripath(&all);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).expect("stdout is one JSON object")
}

/// The plan JSON without its wall-clock fields.
pub fn without_timings(mut v: Value) -> String {
    let obj = v.as_object_mut().expect("object");
    obj.remove("time_s");
    obj.remove("converge_time_s");
    // Where the scenario came from differs by design.
    obj.remove("source");
    serde_json::to_string(&v).expect("encodes")
}

pub fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write");
    p.display().to_string()
}

pub fn paper_text() -> String {
    let o = agripath(&["scenario", "show", "paper"]);
    assert!(o.status.success());
    stdout(&o)
}

/// Drops every timing field, at any depth.
pub fn strip_times(v: &mut Value) {
    match v {
        Value::Object(m) => {
            m.retain(|k, _| !k.contains("time"));
            m.values_mut().for_each(strip_times);
        }
        Value::Array(a) => a.iter_mut().for_each(strip_times),
        _ => {}
    }
}

pub fn compare_json(args: &[&str]) -> Value {
    let mut all = vec!["compare", "--format", "json", "-q"];
    all.extend_from_slice(args);
    let o = agripath(&all);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).expect("stdout is one JSON object")
}

pub const SMALL: [&str; 6] = ["--particles", "20", "--iterations", "15", "--runs", "4"];

/// A 3 arc-second SRTM tile N47E008 of rolling hills (500 +- 200 m), with one void.
pub fn srtm_tile(dir: &Path) {
    use std::f64::consts::TAU;
    let mut bytes = Vec::with_capacity(1201 * 1201 * 2);
    for j in 0..1201 {
        let lat = 48.0 - j as f64 / 1200.0;
        for i in 0..1201 {
            let lon = 8.0 + i as f64 / 1200.0;
            let h = 500.0
                + 200.0 * (TAU * (lat - 47.0) * 37.0).sin() * (TAU * (lon - 8.0) * 25.0).cos();
            let v = if j == 600 && i == 600 {
                -32768
            } else {
                h.round() as i16
            };
            bytes.extend_from_slice(&v.to_be_bytes());
        }
    }
    std::fs::write(dir.join("N47E008.hgt"), bytes).expect("write tile");
}

pub fn srtm_scenario(extra: &str) -> String {
    format!(
        r#"name = "srtm-hills"
[space]
x = [-3000.0, 3000.0]
y = [-3000.0, 3000.0]
z = [0.0, 1500.0]
[start]
position = [-2500.0, -2500.0, 900.0]
[goal]
position = [2500.0, 2500.0, 900.0]
[uav]
mass_kg = 5.0
cargo_kg = 0.0
max_cargo_kg = 1.0
max_path_m = 20000.0
min_agl_m = 60.0
max_alt_m = 1500.0
max_pitch_deg = 30.0
[terrain]
dem = {{ path = "N47E008.hgt"{extra} }}
[geo]
home = [47.5, 8.5, 700.0]
[planner]
particles = 40
iterations = 40
"#
    )
}

/// Result lines keyed by job id, timings dropped.
pub fn results(path: &Path) -> std::collections::BTreeMap<String, String> {
    std::fs::read_to_string(path)
        .expect("results")
        .lines()
        .map(|l| {
            let mut v: Value = serde_json::from_str(l).expect("whole JSON line");
            let id = v["job"].as_str().expect("job id").to_string();
            strip_times(&mut v);
            (id, v.to_string())
        })
        .collect()
}

/// Decodes a PNG figure and checks it is the right size and not blank; returns its pixels.
pub fn figure(path: &Path) -> image::RgbImage {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    assert_eq!(img.dimensions(), (1200, 900), "{}", path.display());
    let mut colours = std::collections::HashSet::new();
    for p in img.pixels() {
        colours.insert(p.0);
    }
    assert!(
        colours.len() > 50,
        "{}: only {} colours",
        path.display(),
        colours.len()
    );
    let svg = std::fs::read_to_string(path.with_extension("svg")).expect("svg");
    assert!(
        svg.contains("<svg") && svg.trim_end().ends_with("</svg>"),
        "{}",
        path.display()
    );
    img
}

pub fn has_colour(img: &image::RgbImage, rgb: [u8; 3]) -> bool {
    img.pixels().any(|p| p.0 == rgb)
}

/// Each file under its final name in `dir` must be whole: it parses as what it claims to be.
pub fn assert_whole_files(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries {
        let path = e.expect("entry").path();
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default();
        if name.starts_with('.') {
            continue; // a temporary name, never a result
        }
        let bytes = std::fs::read(&path).expect("readable");
        match path.extension().and_then(|x| x.to_str()) {
            Some("json") => {
                serde_json::from_slice::<Value>(&bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
            }
            Some("png") => {
                image::load_from_memory(&bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
            }
            Some("svg") => assert!(bytes.ends_with(b"</svg>\n") || bytes.ends_with(b"</svg>")),
            Some("html") => assert!(String::from_utf8_lossy(&bytes)
                .trim_end()
                .ends_with("</html>")),
            Some("csv") => assert!(bytes.ends_with(b"\n"), "{name}"),
            _ => panic!("unexpected file {name}"),
        }
    }
}

/// The small-run preset: enough of a swarm to find the built-ins' paths, quick to run.
pub const QUICK: [&str; 5] = ["--particles", "20", "--iterations", "10", "--quiet"];

/// A command line of the binary being built up: `cmd("plan").arg("paper").quick().json()`.
pub struct Cli {
    command: Command,
}

/// The binary with subcommand `sub`.
pub fn cmd(sub: &str) -> Cli {
    let mut command = Command::cargo_bin("agripath").expect("binary built");
    command.arg(sub);
    Cli { command }
}

impl Cli {
    /// One more argument.
    pub fn arg(mut self, a: impl AsRef<std::ffi::OsStr>) -> Self {
        self.command.arg(a);
        self
    }

    /// More arguments.
    pub fn args<I, S>(mut self, a: I) -> Self
    where
        I: IntoIterator<Item = S>,
        S: AsRef<std::ffi::OsStr>,
    {
        self.command.args(a);
        self
    }

    /// The small-run preset ([`QUICK`]).
    pub fn quick(self) -> Self {
        self.args(QUICK)
    }

    /// Runs in `dir`.
    pub fn current_dir(mut self, dir: &Path) -> Self {
        self.command.current_dir(dir);
        self
    }

    /// Killed after `d` (a hang fails the test instead of stalling it).
    pub fn timeout(mut self, d: std::time::Duration) -> Self {
        self.command.timeout(d);
        self
    }

    /// Runs it, whatever the outcome.
    pub fn output(mut self) -> Output {
        self.command.output().expect("runs")
    }

    /// Runs it; it must succeed.
    pub fn ok(self) -> Output {
        let o = self.output();
        assert!(o.status.success(), "{}", stderr(&o));
        o
    }

    /// Runs it; it must fail, with a message on standard error and nothing on standard
    /// output. Returns the message.
    pub fn fails(self) -> String {
        let o = self.output();
        assert!(!o.status.success(), "succeeded: {}", stdout(&o));
        assert!(o.stdout.is_empty(), "{}", stdout(&o));
        stderr(&o)
    }

    /// Runs it with `--format json`; it must succeed and print one JSON value.
    pub fn json(self) -> Value {
        let o = self.args(["--format", "json"]).ok();
        serde_json::from_slice(&o.stdout).expect("stdout is one JSON value")
    }
}
