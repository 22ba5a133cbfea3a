//! Pins the whole `plan --format json` text of the built-in kinds of job (a leg, an
//! inspection mission, the `spso2021` model, a coverage mission, a mission with energy):
//! a refactor keeps every key, its order and every number, to the byte. Only wall times
//! and the scenario file's absolute location are blanked, since they differ from run to
//! run and from checkout to checkout.

use crate::common::cmd;

/// The JSON text with every `..time_s` value and every `location` replaced by `0`.
fn normalised(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let blank = line.split_once("\": ").filter(|(key, _)| {
            let key = key.trim_start();
            key.ends_with("time_s") || key == "\"location"
        });
        match blank {
            Some((key, value)) => {
                out.push_str(key);
                out.push_str("\": 0");
                if value.ends_with(',') {
                    out.push(',');
                }
            }
            None => out.push_str(line),
        }
        out.push('\n');
    }
    out
}

/// FNV-1a over the bytes of `text`.
fn fnv(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

#[test]
fn normalising_blanks_only_times_and_locations() {
    let text = "{\n  \"time_s\": 1.5,\n  \"converge_time_s\": 2e-3,\n  \"location\": \"/a/b\",\n  \"length_m\": 3.0\n}";
    assert_eq!(
        normalised(text),
        "{\n  \"time_s\": 0,\n  \"converge_time_s\": 0,\n  \"location\": 0,\n  \"length_m\": 3.0\n}\n"
    );
}

#[test]
fn plan_json_is_pinned() {
    let spraying = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/spraying.toml");
    let cases: &[(&str, &str)] = &[
        ("paper", "92f144068acea81a"),
        ("inspection", "ecab41c0dc79bbe0"),
        ("spso-christmas", "892ae0a8c9e30e11"),
        ("fields", "60c739c846fac79f"),
        (spraying, "952c945d2544ac12"),
    ];
    let mut got = Vec::new();
    for (name, want) in cases {
        let o = cmd("plan")
            .args([name, "--seed", "1", "--quiet", "--format", "json"])
            .args(["--particles", "10", "--iterations", "5"])
            .ok();
        let text = String::from_utf8(o.stdout).expect("UTF-8");
        let d = fnv(&normalised(&text));
        got.push(format!("{name}: {d}"));
        if d != *want {
            got.push("  ^ differs".into());
        }
    }
    let text = got.join("\n");
    assert!(!text.contains("differs"), "{text}");
}

/// Pins the coverage plans of the comparison fields and the fields beyond them
/// (bench/coverage/), with the defaults, a 5 m turn radius and the former defaults: the
/// pattern, the flying of it and the report, each to the byte.
#[test]
fn coverage_plans_are_pinned() {
    let bench = concat!(env!("CARGO_MANIFEST_DIR"), "/../../bench/coverage");
    let dir = tempfile::tempdir().expect("temp dir");
    let cases: &[(&str, &str, &str)] = &[
        ("fields/east", "", "a392833a0a853618"),
        ("fields/ee_field_130", "", "30c133aeda3a5b1f"),
        ("fields/us_field2", "", "1eab021e41d67687"),
        (
            "fields/nl_parcel",
            "turn_radius_m = 5.0",
            "8128f07748b9f45b",
        ),
        (
            "fields/east",
            "headland_passes = 2\nturn_radius_m = 6.0",
            "3b240fd12f4f34e5",
        ),
        (
            "fields/us_field1",
            "headland_passes = 0\nline_ends = \"cover\"",
            "cbb5cac4119df00f",
        ),
        ("extra/star", "", "486e9450d9aed901"),
        ("extra/ponds", "", "26418ad4b862da49"),
        ("extra/pylon", "headland_passes = 0", "73f08dd0c3f58383"),
        ("extra/u", "", "68018b85df54b732"),
    ];
    let mut got = Vec::new();
    for (k, (name, keys, want)) in cases.iter().enumerate() {
        let text = std::fs::read_to_string(format!("{bench}/{name}.toml")).expect("bench field");
        let text = text.replace("swath_m = 12.0", &format!("swath_m = 12.0\n{keys}"));
        let file = dir.path().join(format!("case{k}.toml"));
        std::fs::write(&file, text).expect("write");
        let o = cmd("plan")
            .args([file.to_str().expect("utf-8"), "--quiet", "--format", "json"])
            .ok();
        let d = fnv(&normalised(&String::from_utf8(o.stdout).expect("UTF-8")));
        got.push(format!("{name} [{}]: {d}", keys.replace('\n', ", ")));
        if d != *want {
            got.push("  ^ differs".into());
        }
    }
    let text = got.join("\n");
    assert!(!text.contains("differs"), "{text}");
}
