//! Motion-affecting features this parser does not implement, named so the error says which
//! feature it met (never a silent misreading). Lexical ones (`#`, `[ ]`, O-words) are caught by
//! the grammar; this table covers G codes.

use super::code_number::code_text;

/// The error message for a G code (in tenths) that is not implemented or does not exist.
pub(crate) fn unsupported_g(t: i64) -> String {
    let code = code_text('G', t);
    let feature = match t {
        52 => "NURBS motion",
        70 => "lathe diameter mode",
        171 | 181 | 191 => "UVW plane selection",
        330 | 331 => "spindle-synchronised motion",
        382..=385 => "probing",
        520 => "local coordinate offset",
        740 | 760 => "lathe canned cycle",
        930 => "inverse-time feed mode",
        950 => "feed-per-revolution mode",
        _ => return format!("unknown G code {code}"),
    };
    format!("{feature} {code} is not supported")
}

/// Axis letters of machines with more than X, Y, Z.
pub(crate) fn unsupported_axis(letter: char) -> Option<String> {
    "ABCUVW".contains(letter).then(|| {
        format!(
            "axis `{letter}` is not supported: the stage has only X, Y and Z \
                 (`--extra-axes ignore` or `tool` drops it)"
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_the_feature() {
        let table = [
            (760, "lathe canned cycle G76 is not supported"),
            (52, "NURBS motion G5.2 is not supported"),
            (930, "inverse-time feed mode G93 is not supported"),
            (382, "probing G38.2"),
            (330, "G33"),
            (123, "unknown G code G12.3"),
            (1000, "unknown G code G100"),
        ];
        for (t, msg) in table {
            assert!(unsupported_g(t).contains(msg), "{t}: {}", unsupported_g(t));
        }
        assert!(unsupported_axis('A').is_some());
        assert!(unsupported_axis('X').is_none());
    }
}
