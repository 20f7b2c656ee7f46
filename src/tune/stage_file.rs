//! The tuned stage file: the input text with only `jerk`, `jounce` and `crackle` of each axis
//! changed (set, replaced or removed), comments and layout kept (`toml_edit`), and a header
//! comment saying how the limits were found.

use super::limits::Limits;
use crate::stage::AXIS_NAMES;

/// The start of the header comment's lines (a previous header is replaced).
pub const HEADER_MARK: &str = "# nanofeed tune:";

const KEYS: [(usize, &str); 3] = [(3, "jerk"), (4, "jounce"), (5, "crackle")];

/// `text` (a stage file that parsed) with `limits` written and `header` lines (without the
/// `#`) on top.
pub fn rewrite(text: &str, limits: &Limits, header: &[String]) -> Result<String, String> {
    let mut doc: toml_edit::DocumentMut = text.parse().map_err(|e| format!("{e}"))?;
    for (k, axis_limits) in limits.axes.iter().enumerate() {
        let Some(l) = axis_limits else { continue };
        let axis = doc
            .get_mut("axes")
            .and_then(|a| a.get_mut(AXIS_NAMES[k]))
            .and_then(toml_edit::Item::as_table_like_mut)
            .ok_or_else(|| format!("the stage file has no [axes.{}] table", AXIS_NAMES[k]))?;
        for (order, key) in KEYS {
            match l.get(order) {
                None => {
                    axis.remove(key);
                }
                Some(v) => set_number(axis, key, v)?,
            }
        }
    }
    let body = doc.to_string();
    let kept: Vec<&str> = body
        .lines()
        .skip_while(|line| line.starts_with(HEADER_MARK))
        .collect();
    let mut out = String::new();
    for line in header {
        out.push_str(&format!("{HEADER_MARK} {line}\n"));
    }
    out.push_str(&kept.join("\n"));
    out.push('\n');
    Ok(out)
}

/// Sets `key` to `v` written in the shortest exact form (`4.83e7`), keeping a trailing comment.
fn set_number(table: &mut dyn toml_edit::TableLike, key: &str, v: f64) -> Result<(), String> {
    let mut value: toml_edit::Value = format!("{v:e}")
        .parse()
        .map_err(|e| format!("cannot write {key} = {v}: {e}"))?;
    if let Some(old) = table.get(key).and_then(toml_edit::Item::as_value) {
        *value.decor_mut() = old.decor().clone();
    }
    table.insert(key, toml_edit::Item::Value(value));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stage::Stage;

    const STAGE: &str = "# my stage\nunits = \"um\"\nsample_rate_hz = 20000\n\n[axes.x]\n\
        travel = [0.0, 100.0]\nvelocity = 3000.0\nacceleration = 2.0e5\n\
        jerk = 5.0e7 # from the datasheet\ncrackle = 1e15\n";

    #[test]
    fn only_the_limits_change_and_comments_stay() {
        let stage = Stage::from_toml("s.toml", STAGE).unwrap();
        let limits = Limits::time_constant(&stage, 1e-3, 4);
        let out = rewrite(STAGE, &limits, &["budget 1 nm".into()]).unwrap();
        assert!(
            out.starts_with("# nanofeed tune: budget 1 nm\n# my stage\n"),
            "{out}"
        );
        assert!(out.contains("jerk = 2e8 # from the datasheet"), "{out}");
        assert!(out.contains("jounce = 2e11"), "{out}");
        assert!(!out.contains("crackle"), "{out}");
        let tuned = Stage::from_toml("t.toml", &out).unwrap();
        assert_eq!(tuned, limits.apply(&stage));
        // A second run replaces the header instead of stacking another.
        let again = rewrite(&out, &limits, &["budget 2 nm".into()]).unwrap();
        assert!(
            again.starts_with("# nanofeed tune: budget 2 nm\n# my stage\n"),
            "{again}"
        );
    }
}
