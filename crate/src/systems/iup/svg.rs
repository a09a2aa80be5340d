//! Simple SVG floor plans: every `line`, `polyline`, `polygon` and `rect` becomes walls, with `transform`s
//! (matrix, translate, scale, rotate) on the element and its groups applied. SVG's y axis points down, so y is
//! flipped: the plan's y is north. `metres_per_unit` scales SVG user units to metres. Curves (`path`, `circle`)
//! are reported as skipped rather than guessed at.
use super::plan::FloorPlan;
use crate::error::{Error, Location};
use crate::Result;

/// A 2-D affine map [a, b, c, d, e, f]: (x, y) ↦ (a x + c y + e, b x + d y + f), as in SVG.
type Affine = [f64; 6];

fn compose(m: &Affine, n: &Affine) -> Affine {
    [
        m[0] * n[0] + m[2] * n[1],
        m[1] * n[0] + m[3] * n[1],
        m[0] * n[2] + m[2] * n[3],
        m[1] * n[2] + m[3] * n[3],
        m[0] * n[4] + m[2] * n[5] + m[4],
        m[1] * n[4] + m[3] * n[5] + m[5],
    ]
}

fn apply(m: &Affine, p: [f64; 2]) -> [f64; 2] {
    [
        m[0] * p[0] + m[2] * p[1] + m[4],
        m[1] * p[0] + m[3] * p[1] + m[5],
    ]
}

fn numbers(text: &str) -> Option<Vec<f64>> {
    text.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|t| !t.is_empty())
        .map(|t| t.parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect()
}

fn parse_transform(text: &str) -> Option<Affine> {
    let mut m: Affine = [1.0, 0.0, 0.0, 1.0, 0.0, 0.0];
    let mut rest = text.trim();
    while !rest.is_empty() {
        let open = rest.find('(')?;
        // The `)` after the `(`: `a)b(` is no transform (the fuzzer found it panicking here).
        let close = open + rest[open..].find(')')?;
        let name = rest[..open].trim().trim_start_matches(',').trim();
        let v = numbers(&rest[open + 1..close])?;
        let t: Affine = match (name, v.as_slice()) {
            ("matrix", [a, b, c, d, e, f]) => [*a, *b, *c, *d, *e, *f],
            ("translate", [x]) => [1.0, 0.0, 0.0, 1.0, *x, 0.0],
            ("translate", [x, y]) => [1.0, 0.0, 0.0, 1.0, *x, *y],
            ("scale", [s]) => [*s, 0.0, 0.0, *s, 0.0, 0.0],
            ("scale", [sx, sy]) => [*sx, 0.0, 0.0, *sy, 0.0, 0.0],
            ("rotate", [a]) => {
                let (s, c) = a.to_radians().sin_cos();
                [c, s, -s, c, 0.0, 0.0]
            }
            _ => return None,
        };
        m = compose(&m, &t);
        rest = rest[close + 1..].trim();
    }
    Some(m)
}

/// Read walls from an SVG document. Returns the plan and the names of elements skipped (curves, text).
pub fn floor_plan_from_svg(
    name: &str,
    text: &str,
    metres_per_unit: f64,
) -> Result<(FloorPlan, Vec<String>)> {
    if !(metres_per_unit.is_finite() && metres_per_unit > 0.0) {
        return Err(crate::error::setting(
            "svg.metres_per_unit",
            "must be a positive number of metres per SVG unit",
        ));
    }
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        let p = e.pos();
        Error::Parse {
            at: Location {
                file: name.into(),
                line: p.row as u64,
                column: Some(p.col as usize),
            },
            message: format!("SVG: {e}"),
        }
    })?;
    let at = |node: roxmltree::Node, what: &str| {
        let p = doc.text_pos_at(node.range().start);
        Error::Parse {
            at: Location {
                file: name.into(),
                line: p.row as u64,
                column: Some(p.col as usize),
            },
            message: format!("SVG <{}>: {what}", node.tag_name().name()),
        }
    };
    let mut plan = FloorPlan::default();
    let mut skipped = Vec::new();
    let flip: Affine = [metres_per_unit, 0.0, 0.0, -metres_per_unit, 0.0, 0.0];
    for node in doc.descendants().filter(|n| n.is_element()) {
        let tag = node.tag_name().name();
        let points: Vec<[f64; 2]> = match tag {
            "line" => {
                let v: Option<Vec<f64>> = ["x1", "y1", "x2", "y2"]
                    .iter()
                    .map(|k| {
                        numbers(node.attribute(*k).unwrap_or("0")).and_then(|v| v.first().copied())
                    })
                    .collect();
                let v = v.ok_or_else(|| at(node, "x1, y1, x2 and y2 must be numbers"))?;
                vec![[v[0], v[1]], [v[2], v[3]]]
            }
            "polyline" | "polygon" => {
                let v = numbers(node.attribute("points").unwrap_or(""))
                    .filter(|v| v.len() >= 4 && v.len() % 2 == 0)
                    .ok_or_else(|| at(node, "points must be at least two x,y pairs"))?;
                let mut p: Vec<[f64; 2]> = v.chunks(2).map(|c| [c[0], c[1]]).collect();
                if tag == "polygon" {
                    p.push(p[0]);
                }
                p
            }
            "rect" => {
                let v: Option<Vec<f64>> = ["x", "y", "width", "height"]
                    .iter()
                    .map(|k| {
                        numbers(node.attribute(*k).unwrap_or("0")).and_then(|v| v.first().copied())
                    })
                    .collect();
                let v = v.filter(|v| v[2] > 0.0 && v[3] > 0.0).ok_or_else(|| {
                    at(
                        node,
                        "x, y, width and height must be numbers, sizes positive",
                    )
                })?;
                let (x, y, w, h) = (v[0], v[1], v[2], v[3]);
                vec![[x, y], [x + w, y], [x + w, y + h], [x, y + h], [x, y]]
            }
            "path" | "circle" | "ellipse" | "text" => {
                skipped.push(tag.to_string());
                continue;
            }
            _ => continue,
        };
        let mut m = flip;
        let chain: Vec<_> = node.ancestors().collect();
        for n in chain.iter().rev() {
            if let Some(t) = n.attribute("transform") {
                let t = parse_transform(t).ok_or_else(|| at(*n, "unsupported transform"))?;
                m = compose(&m, &t);
            }
        }
        for w in points.windows(2) {
            let (a, b) = (apply(&m, w[0]), apply(&m, w[1]));
            if (a[0] - b[0]).hypot(a[1] - b[1]) > 1e-9 {
                plan.walls.push([a[0], a[1], b[0], b[1]]);
            }
        }
    }
    if plan.walls.is_empty() {
        return Err(Error::File {
            file: name.into(),
            message: "the SVG has no line, polyline, polygon or rect to use as walls".into(),
        });
    }
    plan.validate(name)?;
    Ok((plan, skipped))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_malformed_transform_is_none_not_a_panic() {
        // Found by the svg_plan fuzz target: a `)` before the `(` sliced backwards.
        for t in [
            "a)b(",
            ")(",
            "translate(1",
            "scale)",
            "rotate(",
            "matrix(1 2 3 4 5 6)x)(",
        ] {
            assert!(parse_transform(t).is_none(), "{t}");
        }
        assert!(parse_transform("translate(1, 2) scale(2)").is_some());
    }

    #[test]
    fn lines_polylines_rects_and_transforms_become_walls_in_metres_with_y_up() {
        let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1000 500">
  <g transform="translate(100, 0)">
    <line x1="0" y1="0" x2="200" y2="0"/>
    <rect x="0" y="100" width="100" height="50"/>
  </g>
  <polyline points="0,0 0,100 50,100"/>
  <path d="M 0 0 C 1 1 2 2 3 3"/>
</svg>"#;
        let (plan, skipped) = floor_plan_from_svg("plan.svg", svg, 0.01).unwrap();
        assert_eq!(plan.walls.len(), 1 + 4 + 2);
        let w = plan.walls[0];
        assert!((w[0] - 1.0).abs() < 1e-12 && (w[2] - 3.0).abs() < 1e-12 && w[1] == 0.0);
        // The rect's top edge at SVG y = 100 is 1 m south of the origin.
        assert!((plan.walls[1][1] + 1.0).abs() < 1e-12);
        assert_eq!(skipped, vec!["path".to_string()]);
    }

    #[test]
    fn bad_svg_names_the_file_line_and_column() {
        let e = floor_plan_from_svg(
            "plan.svg",
            "<svg>\n  <line x1=\"a\" y1=\"0\" x2=\"1\" y2=\"1\"/></svg>",
            1.0,
        )
        .unwrap_err()
        .to_string();
        assert!(e.starts_with("plan.svg:2:3"), "{e}");
        let e = floor_plan_from_svg("plan.svg", "<svg><line", 1.0)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("plan.svg:1:"), "{e}");
        let e = floor_plan_from_svg("plan.svg", "<svg/>", 1.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("no line"), "{e}");
        assert!(floor_plan_from_svg("plan.svg", "<svg/>", 0.0)
            .unwrap_err()
            .to_string()
            .contains("metres_per_unit"));
    }
}
