//! SVG figures with plotters: the plan in the x-z plane (the paper's Fig. 7) and the
//! plan-time distribution of a bench.
use crate::bench::BenchReport;
use crate::geometry::{Aabb, Point};
use crate::planner::{Method, Plan};
use crate::region::Region;
use crate::scene::Scene;
use plotters::prelude::*;

type DrawResult<T> = Result<T, Box<dyn std::error::Error>>;

fn pt(p: Point) -> (f64, f64) {
    (p[0], p[1])
}

/// A legend entry: how to draw its swatch, and its text.
enum Swatch {
    Fill(RGBAColor),
    Line(RGBAColor, u32),
    Dot(RGBAColor),
    Triangle(RGBAColor),
}

/// Cells of the view, row by row, merged into runs of one class: the true section of the
/// obstacles and of C in the plane of motion, at the figure's resolution.
fn section_runs(region: &Region, view: &Aabb, cols: usize) -> (f64, Vec<(Point, Point, u8)>) {
    let cell = (view.max[0] - view.min[0]) / cols as f64;
    let rows = ((view.max[1] - view.min[1]) / cell).ceil() as usize;
    let mut runs = Vec::new();
    for r in 0..rows {
        let z0 = view.min[1] + r as f64 * cell;
        let mut run: Option<(usize, u8)> = None;
        for c in 0..=cols {
            let class = if c == cols {
                0
            } else {
                let p = [view.min[0] + (c as f64 + 0.5) * cell, z0 + 0.5 * cell];
                let d = region.obstacle_distance(p);
                if d <= 0.0 {
                    2
                } else if d <= region.reach_m {
                    1
                } else {
                    0
                }
            };
            match run {
                Some((start, k)) if k == class => {
                    let _ = start;
                }
                _ => {
                    if let Some((start, k)) = run {
                        if k > 0 {
                            let x0 = view.min[0] + start as f64 * cell;
                            let x1 = view.min[0] + c as f64 * cell;
                            runs.push(([x0, z0], [x1, z0 + cell], k));
                        }
                    }
                    run = Some((c, class));
                }
            }
        }
    }
    (cell, runs)
}

/// The plan figure: the true sections of the obstacles and of region C in the plane of
/// motion, the RRT tree (light) and the chosen path (bold), start, pseudo goal, via points,
/// actuated goal, goal tip, the simulated tip and base traces, and the part's final pose.
/// The legend sits beside the chart, never over it.
pub fn plan_svg(scene: &Scene, plan: &Plan) -> DrawResult<String> {
    let mut svg = String::new();
    {
        let region = &scene.region;
        let b = region.bounds;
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
        let view = Aabb {
            min: [view.min[0] - pad, view.min[1] - pad],
            max: [view.max[0] + pad, view.max[1] + pad],
        };
        // Equal metres per pixel on both axes; a column on the right for the legend.
        let (plot_w, legend_w) = (760.0f64, 230u32);
        let py = (plot_w * (view.max[1] - view.min[1]) / (view.max[0] - view.min[0]) + 100.0)
            .round()
            .max(440.0) as u32;
        let root = SVGBackend::with_string(&mut svg, (plot_w as u32 + 70 + legend_w, py))
            .into_drawing_area();
        root.fill(&WHITE)?;
        let (left, right) = root.split_horizontally(plot_w as u32 + 70);
        let verdict = match &plan.outcome {
            Some(o) if plan.success => format!("verified, tip error {:.1} mm", 1e3 * o.tip_error_m),
            Some(o) if o.tip_error_m.is_finite() => {
                format!("failed, tip error {:.1} mm", 1e3 * o.tip_error_m)
            }
            Some(_) => "failed: the simulation stopped early".into(),
            None if plan.rollouts > 0 && plan.verifications == 0 => {
                format!("no plan: no rollout of {} landed", plan.rollouts)
            }
            None => "no plan".into(),
        };
        let title = format!(
            "{} on {} (seed {}): {verdict}",
            plan.method.label(),
            scene
                .path
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default(),
            plan.seed,
        );
        let mut chart = ChartBuilder::on(&left)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(view.min[0]..view.max[0], view.min[1]..view.max[1])?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("z (m)")
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(BLACK.mix(0.08))
            .draw()?;
        let mut legend: Vec<(Swatch, String)> = Vec::new();

        // Where an arm cannot reach (IK), in grey.
        if let Some(g) = &region.reachable {
            for iz in 0..g.nz {
                for ix in 0..g.nx {
                    if g.ok[iz * g.nx + ix] {
                        continue;
                    }
                    let c = g.center(ix, iz);
                    let h = 0.5 * g.cell_m;
                    chart.draw_series(std::iter::once(Rectangle::new(
                        [(c[0] - h, c[1] - h), (c[0] + h, c[1] + h)],
                        BLACK.mix(0.12).filled(),
                    )))?;
                }
            }
            legend.push((Swatch::Fill(BLACK.mix(0.12)), "unreachable (IK)".into()));
        }
        // Region C and the obstacles: their true sections in the plane of motion.
        let (_, runs) = section_runs(region, &view, 320);
        chart.draw_series(runs.iter().map(|&(a, c, k)| {
            let color = if k == 2 { RED.mix(0.55) } else { RED.mix(0.09) };
            Rectangle::new([pt(a), pt(c)], color.filled())
        }))?;
        legend.push((Swatch::Fill(RED.mix(0.12)), "contact region C".into()));
        legend.push((Swatch::Fill(RED.mix(0.55)), "obstacle (section)".into()));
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
        legend.push((Swatch::Line(BLACK.mix(0.3), 1), "workspace bounds".into()));
        // The RRT tree, light.
        let tree_color = RGBColor(230, 180, 40);
        chart.draw_series(plan.tree.edges().map(|(a, c)| {
            PathElement::new(vec![pt(a), pt(c)], tree_color.mix(0.45).stroke_width(1))
        }))?;
        legend.push((Swatch::Line(tree_color.to_rgba(), 2), "RRT tree".into()));
        // The chosen path, bold.
        let green = RGBColor(20, 150, 60);
        chart.draw_series(std::iter::once(PathElement::new(
            plan.waypoints.iter().map(|&p| pt(p)).collect::<Vec<_>>(),
            green.stroke_width(3),
        )))?;
        legend.push((
            Swatch::Line(green.to_rgba(), 3),
            "planned path (X_a)".into(),
        ));
        // Simulated traces.
        let every = (plan.trajectory.len() / 600).max(1);
        let purple = RGBColor(140, 60, 170);
        chart.draw_series(std::iter::once(PathElement::new(
            plan.trajectory
                .iter()
                .step_by(every)
                .map(|r| pt(r.base))
                .collect::<Vec<_>>(),
            purple.stroke_width(2),
        )))?;
        legend.push((Swatch::Line(purple.to_rgba(), 2), "simulated base".into()));
        chart.draw_series(std::iter::once(PathElement::new(
            plan.trajectory
                .iter()
                .step_by(every)
                .map(|r| pt(r.tip))
                .collect::<Vec<_>>(),
            BLACK.mix(0.6).stroke_width(1),
        )))?;
        legend.push((Swatch::Line(BLACK.mix(0.6), 1), "simulated tip".into()));
        // The part's final pose, as the simulation left it (a rope bends, a rod does not).
        let blue = RGBColor(40, 80, 200);
        let segs: Vec<_> = plan
            .final_part
            .iter()
            .filter(|s| s.iter().flatten().all(|v| v.is_finite()))
            .collect();
        if !segs.is_empty() {
            chart.draw_series(
                segs.iter()
                    .map(|s| PathElement::new(vec![pt(s[0]), pt(s[1])], blue.stroke_width(3))),
            )?;
            legend.push((
                Swatch::Line(blue.to_rgba(), 3),
                "final pose of the part".into(),
            ));
        }
        // Markers.
        chart.draw_series(std::iter::once(Circle::new(
            pt(scene.start),
            6,
            BLACK.filled(),
        )))?;
        legend.push((Swatch::Dot(BLACK.to_rgba()), "start".into()));
        if let Some(e) = scene.escape {
            chart.draw_series(std::iter::once(Circle::new(
                pt(e),
                5,
                BLACK.mix(0.5).filled(),
            )))?;
            legend.push((Swatch::Dot(BLACK.mix(0.5)), "move out of C".into()));
        }
        let yellow = RGBColor(250, 200, 0);
        if let Some(c) = &plan.candidate {
            chart.draw_series(std::iter::once(Circle::new(pt(c.p), 7, yellow.filled())))?;
            legend.push((Swatch::Dot(yellow.to_rgba()), "pseudo goal X_a(p)".into()));
            if !c.via.is_empty() {
                let orange = RGBColor(240, 120, 20);
                chart.draw_series(
                    c.via
                        .iter()
                        .map(|&w| Circle::new(pt(w), 5, orange.filled())),
                )?;
                legend.push((Swatch::Dot(orange.to_rgba()), "via point".into()));
            }
        }
        chart.draw_series(std::iter::once(Circle::new(
            pt(scene.goal_base),
            7,
            green.filled(),
        )))?;
        legend.push((Swatch::Dot(green.to_rgba()), "actuated goal X_a(g)".into()));
        chart.draw_series(std::iter::once(TriangleMarker::new(
            pt(scene.goal_tip),
            9,
            BLUE.filled(),
        )))?;
        legend.push((Swatch::Triangle(BLUE.to_rgba()), "goal tip".into()));
        if let Some(o) = &plan.outcome {
            if o.tip.iter().all(|v| v.is_finite()) {
                chart.draw_series(std::iter::once(Circle::new(pt(o.tip), 4, BLACK.filled())))?;
                legend.push((Swatch::Dot(BLACK.to_rgba()), "simulated final tip".into()));
            }
        }

        // The legend, in its own column.
        let style = ("sans-serif", 13).into_font();
        for (i, (swatch, text)) in legend.iter().enumerate() {
            let y = 56 + 22 * i as i32;
            let x = 8;
            match swatch {
                Swatch::Fill(c) => {
                    right.draw(&Rectangle::new([(x, y - 6), (x + 16, y + 6)], c.filled()))?
                }
                Swatch::Line(c, w) => right.draw(&PathElement::new(
                    vec![(x, y), (x + 16, y)],
                    c.stroke_width(*w),
                ))?,
                Swatch::Dot(c) => right.draw(&Circle::new((x + 8, y), 5, c.filled()))?,
                Swatch::Triangle(c) => {
                    right.draw(&TriangleMarker::new((x + 8, y), 6, c.filled()))?
                }
            }
            right.draw(&Text::new(text.clone(), (x + 24, y - 7), style.clone()))?;
        }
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
