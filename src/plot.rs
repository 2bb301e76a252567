//! SVG figures with plotters: the plan in the x-z plane (the paper's Fig. 7) and the
//! plan-time distribution of a bench.
use crate::bench::BenchReport;
use crate::geometry::{Aabb, Point};
use crate::planner::{Method, Plan};
use crate::scene::Scene;
use plotters::prelude::*;

type DrawResult<T> = Result<T, Box<dyn std::error::Error>>;

/// The outline of a box grown by `r` (a rounded rectangle), as a closed polygon.
fn grown_outline(b: &Aabb, r: f64) -> Vec<(f64, f64)> {
    let corners = [
        (b.max[0], b.max[1], 0.0),
        (b.min[0], b.max[1], 90.0),
        (b.min[0], b.min[1], 180.0),
        (b.max[0], b.min[1], 270.0),
    ];
    let mut pts = Vec::new();
    for (cx, cz, start) in corners {
        for k in 0..=12 {
            let a = (start + 90.0 * k as f64 / 12.0f64).to_radians();
            pts.push((cx + r * a.cos(), cz + r * a.sin()));
        }
    }
    pts.push(pts[0]);
    pts
}

fn pt(p: Point) -> (f64, f64) {
    (p[0], p[1])
}

/// The plan figure: obstacles, region C, the RRT tree (light) and the chosen path (bold),
/// start, pseudo goal, actuated goal, goal tip, and the simulated tip and base traces.
pub fn plan_svg(scene: &Scene, plan: &Plan) -> DrawResult<String> {
    let mut svg = String::new();
    {
        let b = scene.bounds;
        // The view: the bounds, the goal tip and the simulated traces, padded.
        let mut view = b;
        let traced = plan.trajectory.iter().flat_map(|r| [r.tip, r.base]);
        for p in traced
            .chain([scene.goal_tip])
            .filter(|p| p.iter().all(|v| v.is_finite()))
        {
            for (k, v) in p.iter().enumerate() {
                view.min[k] = view.min[k].min(*v);
                view.max[k] = view.max[k].max(*v);
            }
        }
        let (w, h) = (view.max[0] - view.min[0], view.max[1] - view.min[1]);
        let pad = 0.04 * w.max(h);
        // Equal metres per pixel on both axes; a column on the right for the legend.
        let (plot_w, legend_w) = (760.0, 210u32);
        let py = (plot_w * (h + 2.0 * pad) / (w + 2.0 * pad) + 100.0)
            .round()
            .max(420.0) as u32;
        let root = SVGBackend::with_string(&mut svg, (plot_w as u32 + 70 + legend_w, py))
            .into_drawing_area();
        root.fill(&WHITE)?;
        let title = format!(
            "{} on {} (seed {}): {}",
            plan.method.label(),
            scene
                .path
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default(),
            plan.seed,
            match &plan.outcome {
                Some(o) if plan.success =>
                    format!("verified, tip error {:.1} mm", 1e3 * o.tip_error_m),
                Some(o) => format!("failed, tip error {:.1} mm", 1e3 * o.tip_error_m),
                None => "no path".into(),
            }
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .margin_right(legend_w)
            .build_cartesian_2d(
                view.min[0] - pad..view.max[0] + pad,
                view.min[1] - pad..view.max[1] + pad,
            )?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("z (m)")
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(BLACK.mix(0.08))
            .draw()?;

        // Workspace bounds.
        let bounds = [
            pt(b.min),
            (b.max[0], b.min[1]),
            pt(b.max),
            (b.min[0], b.max[1]),
            pt(b.min),
        ];
        chart.draw_series(std::iter::once(PathElement::new(
            bounds.to_vec(),
            BLACK.mix(0.3).stroke_width(1),
        )))?;
        // Where an arm cannot reach (IK), in grey.
        if let Some(g) = &scene.reachable {
            let mut first = true;
            for iz in 0..g.nz {
                for ix in 0..g.nx {
                    if g.ok[iz * g.nx + ix] {
                        continue;
                    }
                    let c = g.center(ix, iz);
                    let h = 0.5 * g.cell_m;
                    let r = chart.draw_series(std::iter::once(Rectangle::new(
                        [(c[0] - h, c[1] - h), (c[0] + h, c[1] + h)],
                        BLACK.mix(0.12).filled(),
                    )))?;
                    if first {
                        r.label("unreachable (IK)").legend(|(x, y)| {
                            Rectangle::new([(x, y - 5), (x + 14, y + 5)], BLACK.mix(0.12).filled())
                        });
                        first = false;
                    }
                }
            }
        }
        // Region C, then the obstacles on top.
        for (i, o) in scene.obstacles.iter().enumerate() {
            let c = chart.draw_series(std::iter::once(Polygon::new(
                grown_outline(&o.footprint, scene.reach_m),
                RED.mix(0.07).filled(),
            )))?;
            if i == 0 {
                c.label("contact region C").legend(|(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 14, y + 5)], RED.mix(0.15).filled())
                });
            }
            chart.draw_series(std::iter::once(PathElement::new(
                grown_outline(&o.footprint, scene.reach_m),
                RED.mix(0.4).stroke_width(1),
            )))?;
        }
        for (i, o) in scene.obstacles.iter().enumerate() {
            let f = o.footprint;
            let c = chart.draw_series(std::iter::once(Rectangle::new(
                [pt(f.min), pt(f.max)],
                RED.mix(0.55).filled(),
            )))?;
            if i == 0 {
                c.label("obstacle").legend(|(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 14, y + 5)], RED.mix(0.55).filled())
                });
            }
        }
        // The RRT tree, light.
        chart
            .draw_series(plan.tree.edges().map(|(a, c)| {
                PathElement::new(
                    vec![pt(a), pt(c)],
                    RGBColor(230, 180, 40).mix(0.45).stroke_width(1),
                )
            }))?
            .label("RRT tree")
            .legend(|(x, y)| {
                PathElement::new(
                    vec![(x, y), (x + 14, y)],
                    RGBColor(230, 180, 40).stroke_width(2),
                )
            });
        // The chosen path, bold.
        chart
            .draw_series(std::iter::once(PathElement::new(
                plan.waypoints.iter().map(|&p| pt(p)).collect::<Vec<_>>(),
                RGBColor(20, 150, 60).stroke_width(3),
            )))?
            .label("planned path (X_a)")
            .legend(|(x, y)| {
                PathElement::new(
                    vec![(x, y), (x + 14, y)],
                    RGBColor(20, 150, 60).stroke_width(3),
                )
            });
        // Simulated traces.
        let every = (plan.trajectory.len() / 600).max(1);
        chart
            .draw_series(std::iter::once(PathElement::new(
                plan.trajectory
                    .iter()
                    .step_by(every)
                    .map(|r| pt(r.base))
                    .collect::<Vec<_>>(),
                RGBColor(140, 60, 170).stroke_width(2),
            )))?
            .label("simulated base")
            .legend(|(x, y)| {
                PathElement::new(
                    vec![(x, y), (x + 14, y)],
                    RGBColor(140, 60, 170).stroke_width(2),
                )
            });
        chart
            .draw_series(std::iter::once(PathElement::new(
                plan.trajectory
                    .iter()
                    .step_by(every)
                    .map(|r| pt(r.tip))
                    .collect::<Vec<_>>(),
                BLACK.mix(0.6).stroke_width(1),
            )))?
            .label("simulated tip")
            .legend(|(x, y)| {
                PathElement::new(vec![(x, y), (x + 14, y)], BLACK.mix(0.6).stroke_width(1))
            });
        // Markers.
        chart
            .draw_series(std::iter::once(Circle::new(
                pt(scene.start),
                6,
                BLACK.filled(),
            )))?
            .label("start")
            .legend(|(x, y)| Circle::new((x + 7, y), 5, BLACK.filled()));
        if let Some(c) = plan.candidate {
            chart
                .draw_series(std::iter::once(Circle::new(
                    pt(c.p),
                    7,
                    RGBColor(250, 200, 0).filled(),
                )))?
                .label("pseudo goal X_a(p)")
                .legend(|(x, y)| Circle::new((x + 7, y), 5, RGBColor(250, 200, 0).filled()));
        }
        chart
            .draw_series(std::iter::once(Circle::new(
                pt(scene.goal_base),
                7,
                RGBColor(20, 150, 60).filled(),
            )))?
            .label("actuated goal X_a(g)")
            .legend(|(x, y)| Circle::new((x + 7, y), 5, RGBColor(20, 150, 60).filled()));
        chart
            .draw_series(std::iter::once(TriangleMarker::new(
                pt(scene.goal_tip),
                9,
                BLUE.filled(),
            )))?
            .label("goal tip")
            .legend(|(x, y)| TriangleMarker::new((x + 7, y), 6, BLUE.filled()));
        if let Some(o) = &plan.outcome {
            if o.tip.iter().chain(&o.base).all(|v| v.is_finite()) {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![pt(o.base), pt(o.tip)],
                        RGBColor(40, 80, 200).stroke_width(2),
                    )))?
                    .label("final X_a to tip")
                    .legend(|(x, y)| {
                        PathElement::new(
                            vec![(x, y), (x + 14, y)],
                            RGBColor(40, 80, 200).stroke_width(2),
                        )
                    });
            }
            if o.tip.iter().all(|v| v.is_finite()) {
                chart
                    .draw_series(std::iter::once(Circle::new(pt(o.tip), 4, BLACK.filled())))?
                    .label("simulated final tip")
                    .legend(|(x, y)| Circle::new((x + 7, y), 3, BLACK.filled()));
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::Coordinate(plot_w as i32 - 40, 10))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .label_font(("sans-serif", 13))
            .draw()?;
        root.present()?;
    }
    Ok(svg)
}

/// Plan-time distribution of a bench: the empirical CDF of plan time per method.
pub fn bench_svg(report: &BenchReport) -> DrawResult<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (800, 500)).into_drawing_area();
        root.fill(&WHITE)?;
        let ms: Vec<f64> = report.trials.iter().map(|t| 1e3 * t.time_s).collect();
        let hi = ms.iter().cloned().fold(1.0, f64::max) * 1.05;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("Plan time, {} ({} threads)", report.scene, report.threads),
                ("sans-serif", 18),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..hi, 0.0..1.0)?;
        chart
            .configure_mesh()
            .x_desc("plan time (ms)")
            .y_desc("fraction of trials at or below")
            .draw()?;
        for s in &report.summary {
            let color = if s.method == Method::Underactuated {
                RGBColor(20, 150, 60)
            } else {
                RGBColor(200, 60, 60)
            };
            let mut t: Vec<(f64, bool)> = report
                .trials
                .iter()
                .filter(|t| t.method == s.method)
                .map(|t| (1e3 * t.time_s, t.success))
                .collect();
            t.sort_by(|a, b| a.0.total_cmp(&b.0));
            let n = t.len() as f64;
            let pts: Vec<(f64, f64)> = t
                .iter()
                .enumerate()
                .map(|(i, &(x, _))| (x, (i + 1) as f64 / n))
                .collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))?
                .label(format!(
                    "{}: {}/{} verified, median {:.1} ms",
                    s.method.label(),
                    s.successes,
                    s.total,
                    1e3 * s.median_time_s
                ))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 14, y)], color.stroke_width(2))
                });
            // Filled dots for verified successes, hollow for failures.
            chart.draw_series(pts.iter().zip(&t).map(|(&p, &(_, ok))| {
                if ok {
                    Circle::new(p, 3, color.filled())
                } else {
                    Circle::new(p, 3, color.stroke_width(1))
                }
            }))?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .draw()?;
        root.present()?;
    }
    Ok(svg)
}
