//! Reports of consecutive pieces of one setpoint stream joined into the report of the whole.
//!
//! A streamed plan is checked batch by batch, each batch alone (the checker holds rest before
//! and after it, [`super::PADDING`]); the stream separates batches by at least that many rest
//! samples, so every difference window of the whole stream is a window of one batch's check,
//! and the whole's report is the batches' reports joined: per row the worst peak (its time
//! moved to the stream's clock), the start at rest of the first batch and the end at rest of
//! the last.

use super::report::{CheckReport, LimitRow, PathDeviation, Quantity};

impl CheckReport {
    /// Joins the report of the piece that follows, whose clock starts at `offset_s` on this
    /// stream's, and which adds `samples` rows. Rows are matched by axis and quantity; a row
    /// only one of them has is kept as it is.
    pub fn append(&mut self, later: &CheckReport, offset_s: f64, samples: u64) {
        for row in &later.rows {
            let moved = LimitRow {
                at_s: row.at_s + offset_s,
                ..row.clone()
            };
            match self
                .rows
                .iter_mut()
                .find(|r| r.axis == row.axis && r.quantity == row.quantity)
            {
                None => self.rows.push(moved),
                Some(mine) => join_row(mine, moved),
            }
        }
        if let Some(d) = &later.path_deviation
            && self
                .path_deviation
                .as_ref()
                .is_none_or(|mine| d.distance > mine.distance)
        {
            self.path_deviation = Some(PathDeviation {
                at_s: d.at_s + offset_s,
                sample: d.sample + self.samples,
                ..d.clone()
            });
        }
        self.ok = self.holds();
        self.samples += samples;
        self.duration_s = offset_s + later.duration_s;
        if let (Some(d), Some(at)) = (later.max_path_deviation, later.max_path_deviation_at_s)
            && self.max_path_deviation.is_none_or(|mine| d > mine)
        {
            self.max_path_deviation = Some(d);
            self.max_path_deviation_at_s = Some(at + offset_s);
        }
    }
}

fn join_row(mine: &mut LimitRow, later: LimitRow) {
    let (ok, verifiable) = (mine.ok && later.ok, mine.verifiable && later.verifiable);
    match mine.quantity {
        Quantity::StartAtRest => {}
        Quantity::EndAtRest => *mine = later,
        // A NaN peak stays (the checker's own maximum keeps it).
        _ if mine.peak.is_nan() => {}
        _ if later.peak > mine.peak || later.peak.is_nan() => *mine = later,
        _ => {}
    }
    if !matches!(mine.quantity, Quantity::StartAtRest | Quantity::EndAtRest) {
        mine.ok = ok;
        mine.verifiable = verifiable;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(quantity: Quantity, peak: f64, at_s: f64, ok: bool) -> LimitRow {
        LimitRow {
            axis: "x".into(),
            quantity,
            peak,
            limit: Some(1.0),
            utilisation: Some(peak),
            at_s,
            ok,
            verifiable: true,
        }
    }

    fn report(rows: Vec<LimitRow>, duration_s: f64, samples: u64) -> CheckReport {
        CheckReport {
            ok: rows.iter().all(LimitRow::holds),
            format: "trajectory".into(),
            samples,
            period_s: 0.5,
            duration_s,
            max_path_deviation: None,
            max_path_deviation_at_s: None,
            path_deviation: None,
            rows,
            switches: None,
        }
    }

    #[test]
    fn worst_peaks_first_start_last_end() {
        use Quantity::*;
        let mut a = report(
            vec![
                row(StartAtRest, 0.1, 0.0, true),
                row(EndAtRest, 0.2, 2.0, true),
                row(Jerk, 0.9, 1.0, true),
                row(Velocity, 0.5, 1.5, true),
            ],
            2.0,
            5,
        );
        let b = report(
            vec![
                row(StartAtRest, 0.3, 0.0, true),
                row(EndAtRest, 1.5, 3.0, false),
                row(Jerk, 0.7, 0.5, true),
                row(Velocity, 0.8, 2.5, true),
            ],
            3.0,
            7,
        );
        a.append(&b, 10.0, 7);
        let find = |q| a.rows.iter().find(|r| r.quantity == q).unwrap().clone();
        assert_eq!((find(StartAtRest).peak, find(StartAtRest).at_s), (0.1, 0.0));
        assert_eq!((find(EndAtRest).peak, find(EndAtRest).at_s), (1.5, 13.0));
        assert_eq!((find(Jerk).peak, find(Jerk).at_s), (0.9, 1.0));
        assert_eq!((find(Velocity).peak, find(Velocity).at_s), (0.8, 12.5));
        assert!(!a.ok, "the later end not at rest fails the whole");
        assert_eq!((a.samples, a.duration_s), (12, 13.0));
    }

    #[test]
    fn a_failing_smaller_peak_still_fails_the_row() {
        // A row can fail by rounding allowance, not peak order: failure is kept either way.
        let mut a = report(vec![row(Quantity::Crackle, 0.9, 1.0, true)], 2.0, 5);
        let b = report(vec![row(Quantity::Crackle, 0.5, 0.5, false)], 1.0, 3);
        a.append(&b, 2.0, 3);
        assert_eq!(a.rows[0].peak, 0.9);
        assert!(!a.rows[0].ok && !a.ok);
    }

    #[test]
    fn a_nan_peak_of_either_piece_stays() {
        let nan = |first: bool| {
            let peak = |is_nan| if is_nan { f64::NAN } else { 0.5 };
            let mut a = report(vec![row(Quantity::Jerk, peak(first), 1.0, !first)], 2.0, 5);
            let b = report(vec![row(Quantity::Jerk, peak(!first), 0.5, first)], 1.0, 3);
            a.append(&b, 2.0, 3);
            assert!(a.rows[0].peak.is_nan() && !a.ok, "NaN first: {first}");
        };
        nan(true);
        nan(false);
    }
}
