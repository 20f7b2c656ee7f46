//! Table-driven tests, one table per grammar rule.

use super::*;

/// (input, expected recognised text or None for a failure, expected rest)
type Case = (&'static str, Option<&'static str>, &'static str);

fn check(rule: &str, f: impl Fn(&str) -> PResult<'_, &str>, cases: &[Case]) {
    for &(input, want, rest) in cases {
        match (f(input), want) {
            (Ok((r, got)), Some(w)) => {
                assert_eq!((got, r), (w, rest), "{rule}({input:?})");
            }
            (Err(_), None) => {}
            (got, want) => panic!("{rule}({input:?}): got {got:?}, want {want:?}"),
        }
    }
}

#[test]
fn rule_number() {
    check(
        "number",
        number,
        &[
            ("12", Some("12"), ""),
            ("-0.5,", Some("-0.5"), ","),
            ("+.25 x", Some("+.25"), " x"),
            ("3.", Some("3."), ""),
            ("1.5e-3", Some("1.5e-3"), ""),
            ("2E+4", Some("2E+4"), ""),
            ("1e", Some("1"), "e"),
            ("1.2.3", Some("1.2"), ".3"),
            (".", None, ""),
            ("-", None, ""),
            ("nan", None, ""),
            ("inf", None, ""),
            ("e5", None, ""),
        ],
    );
}

#[test]
fn number_value_of_whole_fields() {
    let table: [(&str, Result<f64, &str>); 8] = [
        ("12", Ok(12.0)),
        ("-0.5", Ok(-0.5)),
        ("1.5e-3", Ok(1.5e-3)),
        ("1.2.3", Err("bad number")),
        ("1e", Err("bad number")),
        ("NaN", Err("bad number")),
        ("1e999", Err("number out of range")),
        ("0x10", Err("bad number")),
    ];
    for (text, want) in table {
        assert_eq!(number_value(text), want, "{text:?}");
    }
}

#[test]
fn rule_exponent_and_sign() {
    check(
        "exponent",
        exponent,
        &[
            ("e5", Some("e5"), ""),
            ("E-12x", Some("E-12"), "x"),
            ("e", None, ""),
            ("e+", None, ""),
        ],
    );
    assert_eq!(sign("+1"), Ok(("1", '+')));
    assert_eq!(sign("-1"), Ok(("1", '-')));
    assert!(sign("1").is_err());
}

#[test]
fn rule_blanks_comment_line_end() {
    check(
        "blanks",
        blanks,
        &[(" \t x", Some(" \t "), "x"), ("x", None, "")],
    );
    check(
        "comment",
        comment,
        &[
            ("# hi\nnext", Some("# hi"), "\nnext"),
            ("#\r\n", Some("#"), "\r\n"),
            ("x", None, ""),
        ],
    );
    check(
        "line_end",
        line_end,
        &[
            ("\n1", Some("\n"), "1"),
            ("\r\n1", Some("\r\n"), "1"),
            ("", Some(""), ""),
            ("\r1", None, ""),
        ],
    );
}

#[test]
fn rule_keyword_argument_token() {
    check(
        "keyword",
        keyword,
        &[
            ("units um", Some("units"), " um"),
            ("not-a_knot2 ", Some("not-a_knot2"), " "),
            ("1x", None, ""),
        ],
    );
    check(
        "token",
        token,
        &[
            ("abc,d", Some("abc"), ",d"),
            ("1.5\t2", Some("1.5"), "\t2"),
            ("x#c", Some("x"), "#c"),
            ("µm\n", Some("µm"), "\n"),
            (",", None, ""),
            ("\"q\"", None, ""),
        ],
    );
    check("argument", argument, &[("mm # c", Some("mm"), " # c")]);
}

#[test]
fn rule_separator() {
    check(
        "separator",
        separator,
        &[
            (",2", Some(","), "2"),
            (" , 2", Some(" , "), "2"),
            ("\t2", Some("\t"), "2"),
            (", ,", Some(", "), ","),
            ("2", None, ""),
        ],
    );
}

#[test]
fn rule_column_name() {
    check(
        "column_name",
        column_name,
        &[
            ("x", Some("x"), ""),
            ("x_um", Some("x_um"), ""),
            ("X.1-b", Some("X.1-b"), ""),
            ("1x", None, ""),
            ("_x", None, ""),
        ],
    );
    assert!(is_column_name("label"));
    assert!(!is_column_name("x y"));
    assert!(!is_column_name("12"));
}

#[test]
fn rule_quoted_and_field() {
    assert_eq!(quoted("\"x\",1"), Ok((",1", "x")));
    assert_eq!(quoted("\"\""), Ok(("", "")));
    let err = quoted("\"x\n").unwrap_err();
    assert!(matches!(err, nom::Err::Failure(e) if e.message == "unterminated quoted field"));
    let (rest, f) = field("\"y\" 2").unwrap();
    assert_eq!((rest, f.value, f.raw, f.quoted), (" 2", "y", "\"y\"", true));
    let (rest, f) = field("2.5,").unwrap();
    assert_eq!((rest, f.value, f.raw, f.quoted), (",", "2.5", "2.5", false));
    assert!(field(",").is_err());
}

/// Field values and the unparsed rest, or the failure message.
type RecordWant = Result<(&'static [&'static str], &'static str), &'static str>;

#[test]
fn rule_record() {
    let table: [(&str, RecordWant); 8] = [
        ("1 2", Ok((&["1", "2"], ""))),
        ("1,2,3", Ok((&["1", "2", "3"], ""))),
        ("1 , 2\t3 # c", Ok((&["1", "2", "3"], " # c"))),
        ("x,y,label", Ok((&["x", "y", "label"], ""))),
        ("\"x\",\"y\"", Ok((&["x", "y"], ""))),
        ("1,2 \n", Ok((&["1", "2"], " \n"))),
        ("1,,2", Err("empty field")),
        ("1,2,", Err("empty field")),
    ];
    for (input, want) in table {
        match (record(input), want) {
            (Ok((rest, fields)), Ok((values, want_rest))) => {
                let got: Vec<&str> = fields.iter().map(|f| f.value).collect();
                assert_eq!((got.as_slice(), rest), (values, want_rest), "{input:?}");
            }
            (Err(nom::Err::Failure(e)), Err(msg)) => assert_eq!(e.message, msg, "{input:?}"),
            (got, want) => panic!("record({input:?}): got {got:?}, want {want:?}"),
        }
    }
}

#[test]
fn rule_directive() {
    let (rest, d) = directive("@units um # c").unwrap();
    assert_eq!(
        (d.keyword, d.args.as_slice(), d.text, rest),
        ("units", &["um"][..], "@units um", " # c")
    );
    let (_, d) = directive("@offset 1 2\t3").unwrap();
    assert_eq!(d.args, vec!["1", "2", "3"]);
    let (_, d) = directive("@curve").unwrap();
    assert!(d.args.is_empty());
    assert!(matches!(directive("@ 1"), Err(nom::Err::Failure(_))));
    assert!(matches!(directive("units"), Err(nom::Err::Error(_))));
}

#[test]
fn rule_statement_and_line() {
    let table: [(&str, &str, &str); 6] = [
        ("\n", "", "empty"),
        ("  # only a comment\n", "  # only a comment", "empty"),
        ("@curve closed\r\n", "@curve closed", "directive"),
        (" 1 2 # c\n", " 1 2 # c", "record"),
        ("1\t2", "1\t2", "record"),
        ("x,y\r\n", "x,y", "record"),
    ];
    for (input, text, kind) in table {
        let (rest, (got_text, st)) = line(input).unwrap();
        assert_eq!(rest, "", "{input:?}");
        assert_eq!(got_text, text, "{input:?}");
        let got_kind = match st {
            Statement::Empty => "empty",
            Statement::Directive(_) => "directive",
            Statement::Record(_) => "record",
        };
        assert_eq!(got_kind, kind, "{input:?}");
    }
    for bad in ["1 2 \"x", "1 2\r3", "1,2,"] {
        assert!(matches!(line(bad), Err(nom::Err::Failure(_))), "{bad:?}");
    }
}

#[test]
fn rule_program_numbers_lines() {
    let src = "# c\n@units mm\n\n1 2\n3 4";
    let lines = program(src).unwrap();
    assert_eq!(lines.len(), 5);
    assert_eq!(lines[3].number, 4);
    assert_eq!(lines[4].text, "3 4");
    assert!(program("").unwrap().is_empty());
    let err = program("1 2\n3 \"4\n").unwrap_err();
    assert_eq!(
        crate::program::splinepath::syntax::offset_in("1 2\n3 \"4\n", err.at),
        6
    );
}
