//! Small SVG charts: two axes (linear or log), ticks, labels, polyline and scatter series, a
//! legend. Enough for the documentation's figures and `nanofeed tune --plot`; no dependency.
//!
//! Data coordinates map to the plot area by x ↦ left + w·(s(x) − s(x₀))/(s(x₁) − s(x₀)) with
//! s = identity or log₁₀, y likewise with the SVG's y axis pointing down. Non-finite points
//! (and non-positive ones on a log axis) are skipped.

pub mod ticks;

use std::fmt::Write;

/// Width and height of the SVG (px).
const SIZE: (f64, f64) = (720.0, 440.0);
/// Margins: left, right, top, bottom (px).
const MARGIN: (f64, f64, f64, f64) = (78.0, 24.0, 40.0, 56.0);
/// A line with at most this many vertices shows each as a dot (evaluated points).
const MAX_VERTEX_DOTS: usize = 100;
/// Estimated width of a legend character (px, 12 px sans-serif).
const LEGEND_CHAR_PX: f64 = 6.5;
/// Colours of the series, in order.
const PALETTE: [&str; 6] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#555555",
];

/// How an axis maps data.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// Linear.
    Linear,
    /// Base-10 logarithmic (data must be > 0).
    Log,
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A polyline through the points in order.
    Line,
    /// A dot at each point.
    Points,
    /// A large ring at each point (a marked choice).
    Marked,
    /// A dashed polyline (a limit or a budget).
    Dashed,
}

/// One data series.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// How it is drawn.
    pub style: Style,
    /// (x, y) in data units.
    pub points: Vec<(f64, f64)>,
}

/// A chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Title on top.
    pub title: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// x axis mapping.
    pub x_scale: Scale,
    /// y axis mapping.
    pub y_scale: Scale,
    /// The series, drawn in order.
    pub series: Vec<Series>,
}

/// One axis after its range is known.
struct Axis {
    scale: Scale,
    ticks: Vec<f64>,
    range: (f64, f64),
    pixels: (f64, f64),
}

impl Axis {
    fn new(scale: Scale, values: impl Iterator<Item = f64>, pixels: (f64, f64)) -> Axis {
        let (lo, hi) = values
            .filter(|v| v.is_finite() && (scale == Scale::Linear || *v > 0.0))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        let (lo, hi) = if lo.is_finite() {
            (lo, hi)
        } else {
            (1.0, 10.0)
        };
        let (ticks, range) = match scale {
            Scale::Linear => ticks::linear(lo.min(0.0), hi),
            Scale::Log => ticks::logarithmic(lo, hi),
        };
        Axis {
            scale,
            ticks,
            range,
            pixels,
        }
    }

    fn map(&self, v: f64) -> Option<f64> {
        let s = |x: f64| match self.scale {
            Scale::Linear => Some(x),
            Scale::Log => (x > 0.0).then(|| x.log10()),
        };
        let (a, b, x) = (s(self.range.0)?, s(self.range.1)?, s(v)?);
        x.is_finite()
            .then(|| self.pixels.0 + (self.pixels.1 - self.pixels.0) * (x - a) / (b - a))
    }
}

impl Chart {
    /// The chart as an SVG document.
    pub fn to_svg(&self) -> String {
        let (w, h) = SIZE;
        let (ml, mr, mt, mb) = MARGIN;
        let all = || self.series.iter().flat_map(|s| s.points.iter());
        let x = Axis::new(self.x_scale, all().map(|p| p.0), (ml, w - mr));
        let y = Axis::new(self.y_scale, all().map(|p| p.1), (h - mb, mt));
        let mut svg = String::new();
        let _ = writeln!(
            svg,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#
        );
        let _ = writeln!(svg, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
        let _ = writeln!(
            svg,
            r#"<text class="title" x="{}" y="22" text-anchor="middle" font-size="15">{}</text>"#,
            w / 2.0,
            escape(&self.title)
        );
        draw_axes(&mut svg, &x, &y, (&self.x_label, &self.y_label));
        for (k, s) in self.series.iter().enumerate() {
            draw_series(&mut svg, s, PALETTE[k % PALETTE.len()], (&x, &y));
        }
        self.draw_legend(&mut svg);
        svg.push_str("</svg>\n");
        svg
    }

    fn draw_legend(&self, svg: &mut String) {
        // Top right, where both of the project's charts have room.
        let longest = self
            .series
            .iter()
            .map(|s| s.name.chars().count())
            .max()
            .unwrap_or(0);
        let x0 = SIZE.0 - MARGIN.1 - 36.0 - LEGEND_CHAR_PX * longest as f64;
        let y0 = MARGIN.2 + 14.0;
        for (k, s) in self.series.iter().enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            let yk = y0 + 18.0 * k as f64;
            let mark = match s.style {
                Style::Line => format!(
                    r#"<line x1="{x0}" y1="{yk}" x2="{}" y2="{yk}" stroke="{colour}" stroke-width="2"/>"#,
                    x0 + 18.0
                ),
                Style::Dashed => format!(
                    r#"<line x1="{x0}" y1="{yk}" x2="{}" y2="{yk}" stroke="{colour}" stroke-width="1.5" stroke-dasharray="5,3"/>"#,
                    x0 + 18.0
                ),
                Style::Points | Style::Marked => marker(s.style, x0 + 9.0, yk, colour),
            };
            let _ = writeln!(
                svg,
                r#"<g class="legend">{mark}<text x="{}" y="{}">{}</text></g>"#,
                x0 + 24.0,
                yk + 4.0,
                escape(&s.name)
            );
        }
    }
}

fn draw_axes(svg: &mut String, x: &Axis, y: &Axis, (x_label, y_label): (&str, &str)) {
    let (left, right, bottom, top) = (x.pixels.0, x.pixels.1, y.pixels.0, y.pixels.1);
    let _ = writeln!(
        svg,
        r##"<rect class="frame" x="{left}" y="{top}" width="{}" height="{}" fill="none" stroke="#333"/>"##,
        right - left,
        bottom - top
    );
    for &t in &x.ticks {
        let Some(px) = x.map(t) else { continue };
        let _ = writeln!(
            svg,
            r##"<g class="xtick"><line x1="{px:.2}" y1="{top}" x2="{px:.2}" y2="{bottom}" stroke="#ddd"/><text x="{px:.2}" y="{}" text-anchor="middle">{}</text></g>"##,
            bottom + 16.0,
            ticks::label(t)
        );
    }
    for &t in &y.ticks {
        let Some(py) = y.map(t) else { continue };
        let _ = writeln!(
            svg,
            r##"<g class="ytick"><line x1="{left}" y1="{py:.2}" x2="{right}" y2="{py:.2}" stroke="#ddd"/><text x="{}" y="{:.2}" text-anchor="end">{}</text></g>"##,
            left - 6.0,
            py + 4.0,
            ticks::label(t)
        );
    }
    let _ = writeln!(
        svg,
        r#"<text class="xlabel" x="{}" y="{}" text-anchor="middle">{}</text>"#,
        (left + right) / 2.0,
        bottom + 40.0,
        escape(x_label)
    );
    let (lx, ly) = (18.0, (top + bottom) / 2.0);
    let _ = writeln!(
        svg,
        r#"<text class="ylabel" x="{lx}" y="{ly}" text-anchor="middle" transform="rotate(-90 {lx} {ly})">{}</text>"#,
        escape(y_label)
    );
}

fn draw_series(svg: &mut String, s: &Series, colour: &str, (x, y): (&Axis, &Axis)) {
    let pixels: Vec<(f64, f64)> = s
        .points
        .iter()
        .filter_map(|&(a, b)| Some((x.map(a)?, y.map(b)?)))
        .collect();
    match s.style {
        Style::Line | Style::Dashed => {
            let path: Vec<String> = pixels
                .iter()
                .map(|(a, b)| format!("{a:.2},{b:.2}"))
                .collect();
            let dash = if s.style == Style::Dashed {
                r#" stroke-dasharray="5,3""#
            } else {
                ""
            };
            let _ = writeln!(
                svg,
                r#"<polyline class="series" points="{}" fill="none" stroke="{colour}" stroke-width="1.5"{dash}/>"#,
                path.join(" ")
            );
            if s.style == Style::Line && pixels.len() <= MAX_VERTEX_DOTS {
                for (a, b) in &pixels {
                    let _ = writeln!(
                        svg,
                        r#"<circle class="vertex" cx="{a:.2}" cy="{b:.2}" r="2.5" fill="{colour}"/>"#
                    );
                }
            }
        }
        Style::Points | Style::Marked => {
            let _ = writeln!(svg, r#"<g class="series">"#);
            for (a, b) in pixels {
                let _ = writeln!(svg, "{}", marker(s.style, a, b, colour));
            }
            let _ = writeln!(svg, "</g>");
        }
    }
}

fn marker(style: Style, x: f64, y: f64, colour: &str) -> String {
    if style == Style::Marked {
        format!(
            r#"<circle cx="{x:.2}" cy="{y:.2}" r="8" fill="none" stroke="{colour}" stroke-width="2.5"/>"#
        )
    } else {
        format!(r#"<circle cx="{x:.2}" cy="{y:.2}" r="3.5" fill="{colour}"/>"#)
    }
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chart(x_scale: Scale) -> Chart {
        Chart {
            title: "t < 1".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            x_scale,
            y_scale: Scale::Linear,
            series: vec![
                Series {
                    name: "line".into(),
                    style: Style::Line,
                    points: vec![(0.01, 0.0), (1.0, 5.0), (f64::NAN, 1.0), (3.0, 2.0)],
                },
                Series {
                    name: "chosen".into(),
                    style: Style::Marked,
                    points: vec![(1.0, 5.0)],
                },
            ],
        }
    }

    #[test]
    fn the_svg_has_axes_ticks_series_and_a_legend() {
        let svg = chart(Scale::Linear).to_svg();
        assert!(svg.starts_with("<svg ") && svg.ends_with("</svg>\n"));
        assert_eq!(svg.matches(r#"class="xtick""#).count(), 7, "0 … 3 by 0.5");
        assert_eq!(svg.matches(r#"class="ytick""#).count(), 6, "0 … 5 by 1");
        assert_eq!(svg.matches(r#"class="legend""#).count(), 2);
        assert!(svg.contains("t &lt; 1"), "escaped title");
        // The NaN point is skipped: three vertices.
        let line = svg.lines().find(|l| l.contains("<polyline")).unwrap();
        let points = line.split('"').nth(3).unwrap();
        assert_eq!(points.split(' ').count(), 3, "{line}");
        // The first vertex is at the lower left corner, the peak at the top of the axis.
        assert!(
            points.starts_with(&format!(
                "{:.2},{:.2}",
                MARGIN.0 + 0.01 / 3.0 * (SIZE.0 - MARGIN.0 - MARGIN.1),
                SIZE.1 - MARGIN.3
            )),
            "{points}"
        );
        assert_eq!(
            svg.matches("r=\"8\"").count(),
            2,
            "chosen point and its legend"
        );
    }

    #[test]
    fn a_log_axis_has_decade_ticks() {
        let svg = chart(Scale::Log).to_svg();
        assert_eq!(svg.matches(r#"class="xtick""#).count(), 9, "0.01, 0.02 … 5");
        assert!(svg.contains(">0.01</text>") && svg.contains(">5</text>"));
        assert_eq!(svg.matches(r#"class="vertex""#).count(), 3);
    }
}
