//! `edm plan --format json` documents: each validates against `docs/plan.schema.json` (by a
//! small validator of the keywords the schema uses), carries q, q̇ and q̈ per sample, and its
//! rates are the derivative of its positions: ∫|Z2 q̇| dt from the rates equals the chord
//! rule Σ|Z2(q̄) Δq| over the positions (to 1e-8 rad) and the reported metric. A spatial
//! arm's goal is 3-D unless x,y is asked for, and its end-effector error is the 3-D distance,
//! recomputed here by the kernel's forward kinematics.
#![allow(clippy::unwrap_used)]

use std::process::Command;

use edm_dynamics::disturbance::disturbance_matrix;
use edm_dynamics::jacobian::frame_placement_b;
use edm_dynamics::{JointState, Workspace, evaluate};
use serde_json::Value;

fn edm_plan(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_edm"))
        .arg("plan")
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

fn schema() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/plan.schema.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Errors of `v` against `s` for the keywords the plan schema uses (type, const, enum,
/// required, properties, additionalProperties, items, minItems, maxItems, minimum,
/// exclusiveMinimum, oneOf); `at` names the place.
fn validate(v: &Value, s: &Value, at: &str, errors: &mut Vec<String>) {
    let fail = |errors: &mut Vec<String>, what: String| errors.push(format!("{at}: {what}"));
    if let Some(t) = s.get("type") {
        let types: Vec<&str> = match t {
            Value::String(x) => vec![x.as_str()],
            Value::Array(a) => a.iter().map(|x| x.as_str().unwrap()).collect(),
            _ => panic!("type {t}"),
        };
        let ok = types.iter().any(|t| match *t {
            "object" => v.is_object(),
            "array" => v.is_array(),
            "string" => v.is_string(),
            "number" => v.is_number(),
            "integer" => v.is_u64() || v.is_i64(),
            "boolean" => v.is_boolean(),
            "null" => v.is_null(),
            other => panic!("type {other}"),
        });
        if !ok {
            fail(errors, format!("{v} is not {types:?}"));
            return;
        }
    }
    if let Some(c) = s.get("const")
        && c != v
    {
        fail(errors, format!("{v} is not {c}"));
    }
    if let Some(e) = s.get("enum")
        && !e.as_array().unwrap().contains(v)
    {
        fail(errors, format!("{v} not in {e}"));
    }
    if let Some(n) = v.as_f64() {
        if let Some(m) = s.get("minimum").and_then(Value::as_f64)
            && n < m
        {
            fail(errors, format!("{n} < {m}"));
        }
        if let Some(m) = s.get("exclusiveMinimum").and_then(Value::as_f64)
            && n <= m
        {
            fail(errors, format!("{n} <= {m}"));
        }
    }
    if let Some(obj) = v.as_object() {
        for r in s
            .get("required")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
        {
            if !obj.contains_key(r.as_str().unwrap()) {
                fail(errors, format!("missing {r}"));
            }
        }
        let props = s.get("properties").and_then(Value::as_object);
        for (k, x) in obj {
            match props.and_then(|p| p.get(k)) {
                Some(ps) => validate(x, ps, &format!("{at}.{k}"), errors),
                None => {
                    if let Some(ap) = s.get("additionalProperties") {
                        validate(x, ap, &format!("{at}.{k}"), errors);
                    }
                }
            }
        }
    }
    if let Some(arr) = v.as_array() {
        if let Some(m) = s.get("minItems").and_then(Value::as_u64)
            && (arr.len() as u64) < m
        {
            fail(errors, format!("{} items < {m}", arr.len()));
        }
        if let Some(m) = s.get("maxItems").and_then(Value::as_u64)
            && (arr.len() as u64) > m
        {
            fail(errors, format!("{} items > {m}", arr.len()));
        }
        if let Some(items) = s.get("items") {
            for (i, x) in arr.iter().enumerate() {
                validate(x, items, &format!("{at}[{i}]"), errors);
            }
        }
    }
    if let Some(one) = s.get("oneOf").and_then(Value::as_array) {
        let passing = one
            .iter()
            .filter(|alt| {
                let mut e = Vec::new();
                validate(v, alt, at, &mut e);
                e.is_empty()
            })
            .count();
        if passing != 1 {
            fail(errors, format!("{passing} of the oneOf alternatives match"));
        }
    }
}

fn valid(doc: &Value) {
    let mut errors = Vec::new();
    validate(doc, &schema(), "$", &mut errors);
    assert!(errors.is_empty(), "{errors:#?}");
}

fn rows(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect()
}

#[test]
fn the_validator_refuses_what_the_schema_forbids() {
    let (_, out, err) = edm_plan(&[
        "--model",
        "table1_two_link",
        "--method",
        "straight",
        "--from=-2.6,0.3",
        "--to=-1.0,2.0",
        "--format",
        "json",
    ]);
    let doc: Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {err}"));
    valid(&doc);
    for (key, bad) in [
        ("status", serde_json::json!({"kind": "maybe"})),
        ("metrics", serde_json::json!({})),
        ("goal_ee_n", serde_json::json!([1.0, 2.0])),
    ] {
        let mut d = doc.clone();
        d[key] = bad;
        let mut errors = Vec::new();
        validate(&d, &schema(), "$", &mut errors);
        assert!(!errors.is_empty(), "{key} accepted");
    }
    let mut d = doc.clone();
    d.as_object_mut().unwrap().remove("trajectory");
    let mut errors = Vec::new();
    validate(&d, &schema(), "$", &mut errors);
    assert!(!errors.is_empty(), "a document without samples accepted");
}

#[test]
fn documents_validate_and_their_rates_integrate_to_the_disturbance_of_their_positions() {
    let model = edm_testkit::shipped_model("table2_three_link");
    let mut ws = Workspace::new(&model);
    for (method, goal) in [
        ("straight", "--to=1.2,-0.4,0.9"),
        ("zero-disturbance", "--to-ee=1.5,1.8"),
        ("zero-disturbance", "--to=1.2,-0.4,0.9"),
    ] {
        let (code, out, err) = edm_plan(&[
            "--model",
            "table2_three_link",
            "--method",
            method,
            "--from=0.3,1.0,0.8",
            goal,
            "--duration",
            "2",
            "--profile",
            "half-sine",
            "--format",
            "json",
        ]);
        let doc: Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {err}"));
        valid(&doc);
        let stopped = doc["status"]["kind"] == "stopped_short";
        // The documented exit code: 3 when the joint goal is stopped short of.
        assert_eq!(
            code,
            Some(if stopped { 3 } else { 0 }),
            "{method} {goal}: {err}"
        );
        let traj = &doc["trajectory"];
        let t: Vec<f64> = traj["t"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let (q, qd, qdd) = (rows(&traj["q"]), rows(&traj["qd"]), rows(&traj["qdd"]));
        // From the rates: trapezoid rule of |Z2 q̇|; from the positions: the chord rule.
        let mut rate = Vec::with_capacity(t.len());
        for k in 0..t.len() {
            let s = JointState {
                q: &q[k],
                qd: &qd[k],
                qdd: &qdd[k],
            };
            evaluate(&model, &mut ws, s).unwrap();
            rate.push(ws.omega_b().norm());
        }
        // Composite Simpson over the (even number of) intervals.
        assert_eq!(t.len() % 2, 1);
        let h = t[1] - t[0];
        let from_rates: f64 = (0..(t.len() - 1) / 2)
            .map(|p| h / 3.0 * (rate[2 * p] + 4.0 * rate[2 * p + 1] + rate[2 * p + 2]))
            .sum();
        let mut from_positions = 0.0;
        for k in 1..t.len() {
            let mid: Vec<f64> = (0..3).map(|j| 0.5 * (q[k][j] + q[k - 1][j])).collect();
            disturbance_matrix(&model, &mut ws, &mid).unwrap();
            let dq: Vec<f64> = (0..3).map(|j| q[k][j] - q[k - 1][j]).collect();
            let v: f64 = (0..3)
                .map(|r| (0..3).map(|j| ws.z2()[(r, j)] * dq[j]).sum::<f64>().powi(2))
                .sum();
            from_positions += v.sqrt();
        }
        let metric = doc["metrics"]["rotational_disturbance_rad"]
            .as_f64()
            .unwrap();
        println!(
            "{method} {goal}: ∫|Z2 q̇|dt {from_rates:.9e} (rates), {from_positions:.9e} \
             (positions), {metric:.9e} (metric)"
        );
        assert!(
            (from_rates - from_positions).abs() < 1e-8,
            "{method} {goal}"
        );
        assert!((from_rates - metric).abs() < 1e-8, "{method} {goal}");
        // q̈ is the derivative of q̇ (central differences, away from the ends).
        for k in (1..t.len() - 1).step_by(97) {
            for j in 0..3 {
                let d = (qd[k + 1][j] - qd[k - 1][j]) / (t[k + 1] - t[k - 1]);
                assert!((d - qdd[k][j]).abs() < 1e-3 * (1.0 + d.abs()), "{k} {j}");
            }
        }
    }
}

#[test]
fn a_spatial_arm_takes_a_3d_goal_and_reports_the_3d_error() {
    let model = edm_testkit::shipped_model("arm7_large_spacecraft");
    let n = model.dof();
    assert_eq!(n, 7);
    let from = vec![0.0, 0.6, 0.0, -1.0, 0.0, 0.9, 0.0];
    let from_text = format!(
        "--from={}",
        from.iter()
            .map(f64::to_string)
            .collect::<Vec<_>>()
            .join(",")
    );
    let mut ws = Workspace::new(&model);
    let ee = |ws: &mut Workspace, q: &[f64]| {
        disturbance_matrix(&model, ws, q).unwrap();
        frame_placement_b(&model, ws, model.end_effector())
            .unwrap()
            .pos
    };
    let x0 = ee(&mut ws, &from);
    let goal = x0 + nalgebra::Vector3::new(0.05, -0.04, 0.03);
    let goal3 = format!("--to-ee={},{},{}", goal.x, goal.y, goal.z);
    let goal2 = format!("--to-ee={},{}", goal.x, goal.y);
    let base = [
        "--model",
        "arm7_large_spacecraft",
        "--method",
        "straight",
        &from_text,
    ];
    // X,Y alone on a spatial arm is refused, with the way out in one sentence.
    let (code, _, err) = edm_plan(&[&base[..], &[goal2.as_str()]].concat());
    assert_eq!(code, Some(1));
    assert!(err.contains("X,Y,Z") && err.contains("x,y"), "{err}");
    assert!(err.lines().count() <= 2 && err.len() < 300, "{err}");
    // X,Y,Z: the end effector ends at the 3-D goal.
    let (code, out, err) = edm_plan(&[&base[..], &[goal3.as_str(), "--format", "json"]].concat());
    assert_eq!(code, Some(0), "{err}");
    let doc: Value = serde_json::from_str(&out).unwrap();
    valid(&doc);
    assert_eq!(
        doc["settings"]["ee_axes"],
        serde_json::json!(["x", "y", "z"])
    );
    let end = rows(&doc["trajectory"]["q"]).last().unwrap().clone();
    assert!((ee(&mut ws, &end) - goal).norm() < 1e-9);
    // x,y asked for explicitly: z is free, and the output says so.
    let (code, out, err) = edm_plan(
        &[
            &base[..],
            &[goal2.as_str(), "--ee-axes", "x,y", "--format", "json"],
        ]
        .concat(),
    );
    assert_eq!(code, Some(0), "{err}");
    let doc: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(doc["settings"]["ee_axes"], serde_json::json!(["x", "y"]));
    let end = rows(&doc["trajectory"]["q"]).last().unwrap().clone();
    assert!((ee(&mut ws, &end) - goal).xy().norm() < 1e-9);
    // A joint goal the paper's method stops short of: ee_error_m is the 3-D distance between
    // the end effector at the end and at the goal configuration.
    let to: Vec<f64> = from.iter().map(|v| v + 0.2).collect();
    let to_text = format!(
        "--to={}",
        to.iter().map(f64::to_string).collect::<Vec<_>>().join(",")
    );
    let zero = [
        "--model",
        "arm7_large_spacecraft",
        "--method",
        "zero-disturbance",
        &from_text,
        &to_text,
        "--format",
        "json",
    ];
    let (code, out, err) = edm_plan(&zero);
    assert!(code == Some(0) || code == Some(3), "{err}");
    let doc: Value = serde_json::from_str(&out).unwrap();
    valid(&doc);
    let g = doc["goal_ee_n"].as_array().unwrap();
    let x_goal = ee(&mut ws, &to);
    for i in 0..3 {
        assert!((g[i].as_f64().unwrap() - x_goal[i]).abs() < 1e-12);
    }
    let end = rows(&doc["trajectory"]["q"]).last().unwrap().clone();
    let expected = (ee(&mut ws, &end) - x_goal).norm();
    let reported = doc["metrics"]["ee_error_m"].as_f64().unwrap();
    println!(
        "7-DOF joint goal: {:?}, ee error {reported:.6e} m",
        doc["status"]
    );
    assert!(
        (reported - expected).abs() < 1e-12,
        "{reported} vs {expected}"
    );
}
