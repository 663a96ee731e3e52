//! Joint trajectories from CSV: header `t,<joint names…>` (any column order, each of the
//! model's joints exactly once), one row per sample: time (s), then positions (rad or m).
//! Lines starting with `#` are comments; blanks around fields are ignored. The samples are
//! interpolated by a [`SplineTrajectory`] (clamped cubic, C²).

use std::io::Read;

use edm_numeric::{CurveError, SplineTrajectory};

use super::TrajectoryError;

/// Largest magnitude of a time (s) or position (rad or m) in a trajectory CSV: 1e9 s is 31
/// years, 1e9 rad or m is no arm; beyond it, the spline's derivatives (value / Δt²) may
/// overflow.
pub const MAX_CSV_MAGNITUDE: f64 = 1e9;

/// Smallest time between two rows (s): with positions bounded by [`MAX_CSV_MAGNITUDE`], the
/// spline's accelerations (Δq / Δt²) stay finite.
pub const MIN_CSV_TIME_STEP: f64 = 1e-9;

/// Parses a trajectory for a model with joints `joint_names` (in model order); the result's
/// values are in that order whatever the column order.
pub fn parse_csv(
    reader: impl Read,
    joint_names: &[&str],
) -> Result<SplineTrajectory, TrajectoryError> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(reader);
    let header = rdr
        .headers()
        .map_err(|e| TrajectoryError::Csv(e.to_string()))?
        .clone();
    let columns = map_header(&header, joint_names)?;
    let mut times = Vec::new();
    let mut samples: Vec<Vec<f64>> = Vec::new();
    for record in rdr.records() {
        let record = record.map_err(|e| TrajectoryError::Csv(e.to_string()))?;
        let line = record.position().map_or(0, |p| p.line() as usize);
        let mut row = vec![0.0; joint_names.len()];
        let mut time = 0.0;
        for (c, field) in record.iter().enumerate() {
            let name = header.get(c).unwrap_or("?");
            let v: f64 = field.parse().map_err(|_| TrajectoryError::NotANumber {
                line,
                column: name.to_owned(),
                text: field.to_owned(),
            })?;
            if !v.is_finite() {
                return Err(TrajectoryError::NonFinite {
                    line,
                    column: name.to_owned(),
                });
            }
            if v.abs() > MAX_CSV_MAGNITUDE {
                return Err(TrajectoryError::OutOfRange {
                    line,
                    column: name.to_owned(),
                    value: v,
                    limit: MAX_CSV_MAGNITUDE,
                });
            }
            match columns[c] {
                None => time = v,
                Some(j) => row[j] = v,
            }
        }
        if let Some(&previous) = times.last()
            && time <= previous
        {
            return Err(TrajectoryError::NonMonotonic {
                line,
                previous,
                time,
            });
        }
        if let Some(&previous) = times.last()
            && time - previous < MIN_CSV_TIME_STEP
        {
            return Err(TrajectoryError::StepTooSmall {
                line,
                previous,
                time,
                min: MIN_CSV_TIME_STEP,
            });
        }
        times.push(time);
        samples.push(row);
    }
    if times.len() < 2 {
        return Err(CurveError::TooFewSamples(times.len()).into());
    }
    Ok(SplineTrajectory::new(times, &samples)?)
}

/// For each column: `None` for the time column, `Some(j)` for the model's joint j.
fn map_header(
    header: &csv::StringRecord,
    joint_names: &[&str],
) -> Result<Vec<Option<usize>>, TrajectoryError> {
    let known = || joint_names.join(", ");
    if header.get(0) != Some("t") {
        return Err(TrajectoryError::Header(format!(
            "the first column must be 't' (time, s), found '{}'; expected header: t,{}",
            header.get(0).unwrap_or(""),
            joint_names.join(",")
        )));
    }
    let mut columns = vec![None];
    let mut seen = vec![false; joint_names.len()];
    for name in header.iter().skip(1) {
        let j = joint_names.iter().position(|n| *n == name).ok_or_else(|| {
            TrajectoryError::Header(format!(
                "unknown joint '{name}'; the model's joints are: {}",
                known()
            ))
        })?;
        if seen[j] {
            return Err(TrajectoryError::Header(format!(
                "joint '{name}' appears twice"
            )));
        }
        seen[j] = true;
        columns.push(Some(j));
    }
    let missing: Vec<&str> = joint_names
        .iter()
        .zip(&seen)
        .filter(|(_, s)| !**s)
        .map(|(n, _)| *n)
        .collect();
    if !missing.is_empty() {
        return Err(TrajectoryError::Header(format!(
            "no column for joint(s) {}; every joint needs one (the model's joints are: {})",
            missing.join(", "),
            known()
        )));
    }
    Ok(columns)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::super::Side;
    use super::*;

    const NAMES: [&str; 2] = ["shoulder", "elbow"];

    #[test]
    fn columns_in_any_order_map_to_the_model_order() {
        let text = "# a comment\nt, elbow, shoulder\n0, 0.5, 0.1\n1.0, 1.5, 0.2\n";
        let s = parse_csv(text.as_bytes(), &NAMES).unwrap();
        let (mut q, mut qd, mut qdd) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        s.sample(1.0, Side::Left, &mut q, &mut qd, &mut qdd);
        assert_eq!(q, [0.2, 1.5]);
    }

    #[test]
    fn bad_input_gives_clear_errors() {
        let err = |text: &str| parse_csv(text.as_bytes(), &NAMES).unwrap_err().to_string();
        assert!(err("t,shoulder,wrist\n0,0,0\n1,1,1\n").contains("unknown joint 'wrist'"));
        assert!(err("t,shoulder,wrist\n").contains("shoulder, elbow"));
        assert!(err("t,shoulder\n0,0\n1,1\n").contains("no column for joint(s) elbow"));
        assert!(err("time,shoulder,elbow\n").contains("first column must be 't'"));
        assert!(err("t,shoulder,shoulder,elbow\n").contains("twice"));
        let e = err("t,shoulder,elbow\n0,0,0\n1,1,1\n0.5,2,2\n");
        assert!(e.contains("line 4") && e.contains("increase"), "{e}");
        assert!(err("t,shoulder,elbow\n0,0,NaN\n1,1,1\n").contains("not finite"));
        assert!(err("t,shoulder,elbow\n0,0,x\n1,1,1\n").contains("'x'"));
        assert!(err("t,shoulder,elbow\n0,0\n").contains("CSV"));
        assert!(err("t,shoulder,elbow\n0,0,0\n").contains("at least 2"));
        // Huge but finite: out of range, named, said once.
        let e = err("t,shoulder,elbow\n0,0,0\n1,1e308,1\n");
        assert!(
            e.contains("line 3") && e.contains("'shoulder'") && e.contains("1e308"),
            "{e}"
        );
        assert!(!e.contains("finite"), "{e}");
        let e = err("t,shoulder,elbow\n0,0,0\n1e308,1,1\n");
        assert!(e.contains("column 't'") && e.contains("beyond"), "{e}");
    }

    #[test]
    fn generated_files_give_a_finite_trajectory_or_a_clear_error() {
        const CELLS: &[&str] = &[
            "0", "0.5", "1", "-1", "2", "1e9", "1e10", "1e308", "-1e308", "nan", "inf", "", "x",
            "1e-300", "3.0", "#", "0.25",
        ];
        let mut state = edm_testkit::random::Seeded::new(0x5eed_0017);
        for _ in edm_testkit::fuzz::cases(1500) {
            let rows = (state.word() % 6) as usize;
            let mut text = String::from("t,shoulder,elbow\n");
            for r in 0..rows {
                // Mostly increasing times, so that many files reach the spline.
                let t = if state.word().is_multiple_of(4) {
                    CELLS[(state.word() % CELLS.len() as u64) as usize].to_owned()
                } else {
                    format!("{}", r as f64 * 0.5)
                };
                let cells = 1 + (state.word() % 3) as usize;
                let rest: Vec<&str> = (0..cells)
                    .map(|_| CELLS[(state.word() % CELLS.len() as u64) as usize])
                    .collect();
                text += &format!("{t},{}\n", rest.join(","));
            }
            match parse_csv(text.as_bytes(), &NAMES) {
                Ok(s) => {
                    let (mut q, mut qd, mut qdd) = ([0.0; 2], [0.0; 2], [0.0; 2]);
                    for k in 0..=20 {
                        let t = s.start_time() + (s.end_time() - s.start_time()) * k as f64 / 20.0;
                        s.sample(t, Side::Left, &mut q, &mut qd, &mut qdd);
                        assert!(
                            q.iter().chain(&qd).chain(&qdd).all(|x| x.is_finite()),
                            "{text}"
                        );
                    }
                }
                Err(e) => {
                    let msg = e.to_string();
                    assert!(
                        msg.contains("trajectory") || msg.contains("sample"),
                        "{msg}"
                    );
                }
            }
        }
    }
}
