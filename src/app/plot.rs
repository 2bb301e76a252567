//! SVG figures with plotters: the plan in its plane (the paper's Fig. 7) or, for a 3-D
//! scene, from the top and the side, and the plan-time distribution of a bench.
use crate::app::bench::BenchReport;
use crate::planner::{Method, Plan};
use crate::world::geometry::{axis_name, lift, world_axis, Aabb, Point};
use crate::world::region::Region;
use crate::world::scene::Scene;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

type DrawResult<T> = Result<T, Box<dyn std::error::Error>>;

/// One 2-D view of the actuated space: the coordinates drawn across and up, and where the
/// sections of C and the obstacles are cut (the other coordinate of a 3-D scene).
struct View<const D: usize> {
    across: usize,
    up: usize,
    /// A point of the section's plane (only its other coordinate matters).
    cut: Point<D>,
}

impl<const D: usize> View<D> {
    /// The views of a scene: its plane, or a top view (x-y) cut at `at`'s z and a side
    /// view (x-z) cut at its y.
    fn of(at: Point<D>) -> Vec<View<D>> {
        if D == 2 {
            vec![View {
                across: 0,
                up: 1,
                cut: at,
            }]
        } else {
            vec![
                View {
                    across: 0,
                    up: 1,
                    cut: at,
                },
                View {
                    across: 0,
                    up: 2,
                    cut: at,
                },
            ]
        }
    }

    fn pt(&self, p: Point<D>) -> (f64, f64) {
        (p[self.across], p[self.up])
    }

    /// The point of the section's plane drawn at (u, v).
    fn point(&self, u: f64, v: f64) -> Point<D> {
        let mut p = self.cut;
        p[self.across] = u;
        p[self.up] = v;
        p
    }

    /// The coordinate the section cuts (3-D only).
    fn other(&self) -> Option<usize> {
        (0..D).find(|&i| i != self.across && i != self.up)
    }

    fn name(&self, i: usize) -> &'static str {
        axis_name::<D>(i)
    }
}

/// A legend entry: how to draw its swatch, and its text.
enum Swatch {
    Fill(RGBAColor),
    Line(RGBAColor, u32),
    Dot(RGBAColor),
    Triangle(RGBAColor),
}

/// A rectangle of the view: corners (across, up).
type Run = ((f64, f64), (f64, f64), u8);

/// Cells of the view, row by row, merged into runs of one class: the true section of the
/// obstacles and of C in the view's plane, at the figure's resolution.
fn section_runs<const D: usize>(
    region: &Region<D>,
    view: &View<D>,
    lo: (f64, f64),
    hi: (f64, f64),
    cols: usize,
) -> Vec<Run> {
    let class = |p: Point<D>| {
        let d = region.obstacle_distance(p);
        if d <= 0.0 {
            2
        } else if d <= region.reach_m {
            1
        } else {
            0
        }
    };
    runs_of(view, lo, hi, cols, &class)
}

/// Cells of the view merged row by row into runs of one nonzero class of `class` (at each
/// cell's centre).
fn runs_of<const D: usize>(
    view: &View<D>,
    lo: (f64, f64),
    hi: (f64, f64),
    cols: usize,
    class: &dyn Fn(Point<D>) -> u8,
) -> Vec<Run> {
    let cell = (hi.0 - lo.0) / cols as f64;
    let rows = ((hi.1 - lo.1) / cell).ceil() as usize;
    let mut runs = Vec::new();
    for r in 0..rows {
        let z0 = lo.1 + r as f64 * cell;
        let mut run: Option<(usize, u8)> = None;
        for c in 0..=cols {
            let class = if c == cols {
                0
            } else {
                class(view.point(lo.0 + (c as f64 + 0.5) * cell, z0 + 0.5 * cell))
            };
            match run {
                Some((_, k)) if k == class => {}
                _ => {
                    if let Some((start, k)) = run {
                        if k > 0 {
                            let x0 = lo.0 + start as f64 * cell;
                            let x1 = lo.0 + c as f64 * cell;
                            runs.push(((x0, z0), (x1, z0 + cell), k));
                        }
                    }
                    run = Some((c, class));
                }
            }
        }
    }
    runs
}

/// The plan figure: the true sections of the obstacles and of region C, the RRT tree
/// (light) and the chosen path (bold), start, pseudo goal, via points, actuated goal, goal
/// tip, the simulated tip and base traces, and the part's final pose. A planar scene is
/// drawn in its plane (the paper's Fig. 7); a 3-D scene twice, from the top (x-y, sections
/// cut at the pseudo goal's height) and from the side (x-z, cut at its y). The legend sits
/// beside the charts, never over them.
pub fn plan_svg<const D: usize>(scene: &Scene<D>, plan: &Plan<D>) -> DrawResult<String> {
    let mut svg = String::new();
    {
        let view = padded_view(scene, plan);
        // Sections through the pseudo goal (else the goal) in 3-D.
        let cut = plan.candidate.as_ref().map_or(scene.goal_base, |c| c.p);
        let views = View::of(cut);
        // Equal metres per pixel on both axes; a column on the right for the legend.
        let (plot_w, legend_w) = (if D == 2 { 760.0f64 } else { 560.0 }, 230u32);
        let py = figure_height(&views, &view, plot_w);
        let panel_w = plot_w as u32 + 70;
        let root = SVGBackend::with_string(&mut svg, (panel_w * views.len() as u32 + legend_w, py))
            .into_drawing_area();
        root.fill(&WHITE)?;
        let title = plan_title(scene, plan);
        // A planar plan's title is its chart's caption; a 3-D plan's spans both views.
        let root = if D == 2 {
            root
        } else {
            root.titled(&title, ("sans-serif", 18))?
        };
        let (charts, right) = root.split_horizontally(panel_w * views.len() as u32);
        let panels = charts.split_evenly((1, views.len()));
        let mut legend = Entries::new();
        for (i, (v, area)) in views.iter().zip(&panels).enumerate() {
            let caption = view_caption(&title, i, v);
            let first = i == 0;
            draw_view(
                area,
                scene,
                plan,
                v,
                &view,
                caption,
                if first { Some(&mut legend) } else { None },
            )?;
        }
        draw_legend(&right, &legend)?;
        root.present()?;
    }
    Ok(svg)
}

/// What the figure shows: the bounds, the goal tip and the simulated traces, padded.
fn padded_view<const D: usize>(scene: &Scene<D>, plan: &Plan<D>) -> Aabb<D> {
    let mut view = scene.region.bounds;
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
    let extent = (0..D)
        .map(|k| view.max[k] - view.min[k])
        .fold(0.0, f64::max);
    let pad = 0.04 * extent;
    Aabb {
        min: view.min.map(|v| v - pad),
        max: view.max.map(|v| v + pad),
    }
}

/// The figure's height in pixels: the tallest view at `plot_w` pixels across, with equal
/// metres per pixel on both axes, and at least 440.
fn figure_height<const D: usize>(views: &[View<D>], view: &Aabb<D>, plot_w: f64) -> u32 {
    views
        .iter()
        .map(|v| {
            (plot_w * (view.max[v.up] - view.min[v.up]) / (view.max[v.across] - view.min[v.across])
                + 100.0)
                .round()
                .max(440.0) as u32
        })
        .max()
        .unwrap_or(440)
}

/// The figure's title: method, scene file, seed and how the plan ended.
fn plan_title<const D: usize>(scene: &Scene<D>, plan: &Plan<D>) -> String {
    let verdict = match &plan.outcome {
        Some(o) if plan.success => format!("verified, tip error {:.1} mm", 1e3 * o.tip_error_m),
        Some(o) if o.tip_error_m.is_finite() => {
            format!("failed, tip error {:.1} mm", 1e3 * o.tip_error_m)
        }
        Some(_) => "failed: the simulation stopped early".into(),
        None if plan.stats.rollouts > 0 && plan.stats.verifications == 0 => {
            format!("no plan: no rollout of {} landed", plan.stats.rollouts)
        }
        None => "no plan".into(),
    };
    format!(
        "{} on {} (seed {}): {verdict}",
        plan.method.label(),
        scene
            .path
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default(),
        plan.seed,
    )
}

/// The caption of view `i`: the title in a plane, else which view and where C is cut.
fn view_caption<const D: usize>(title: &str, i: usize, v: &View<D>) -> String {
    match v.other() {
        None => title.to_string(),
        Some(o) => format!(
            "{} view ({}-{}), C cut at {} = {:.2} m",
            if i == 0 { "top" } else { "side" },
            v.name(v.across),
            v.name(v.up),
            v.name(o),
            v.cut[o]
        ),
    }
}

/// The legend, in its own column `right`.
fn draw_legend<DB: DrawingBackend>(
    right: &DrawingArea<DB, plotters::coord::Shift>,
    legend: &[(Swatch, String)],
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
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
            Swatch::Triangle(c) => right.draw(&TriangleMarker::new((x + 8, y), 6, c.filled()))?,
        }
        right.draw(&Text::new(text.clone(), (x + 24, y - 7), style.clone()))?;
    }
    Ok(())
}

/// A chart of the plan figure: metres across and up.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Legend entries, in the order the figure draws them.
type Entries = Vec<(Swatch, String)>;

/// One chart of the plan figure in `area`, seen through `v`; adds the legend's entries if
/// `legend` is given. The stages draw over one another in this order.
fn draw_view<const D: usize, DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    scene: &Scene<D>,
    plan: &Plan<D>,
    v: &View<D>,
    view: &Aabb<D>,
    caption: String,
    legend: Option<&mut Entries>,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let mut chart = chart_frame(area, v, view, caption)?;
    let mut entries = Entries::new();
    let e = &mut entries;
    draw_unreachable(&mut chart, &scene.region, v, e)?;
    draw_sections(&mut chart, &scene.region, v, view, e)?;
    draw_shadows(&mut chart, scene, v, view, e)?;
    draw_bounds(&mut chart, &scene.region.bounds, v, e)?;
    draw_tree_and_path(&mut chart, plan, v, e)?;
    draw_traces(&mut chart, plan, v, e)?;
    draw_final_part(&mut chart, plan, v, e)?;
    draw_markers(&mut chart, scene, plan, v, e)?;
    if let Some(l) = legend {
        l.extend(entries);
    }
    Ok(())
}

/// The chart's frame: caption, axes with their labels, a faint grid.
fn chart_frame<'a, const D: usize, DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    v: &View<D>,
    view: &Aabb<D>,
    caption: String,
) -> DrawResult<Chart<'a, DB>>
where
    DB::ErrorType: 'static,
{
    let (a, u) = (v.across, v.up);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(view.min[a]..view.max[a], view.min[u]..view.max[u])?;
    chart
        .configure_mesh()
        .x_desc(format!("{} (m)", v.name(a)))
        .y_desc(format!("{} (m)", v.name(u)))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.08))
        .draw()?;
    Ok(chart)
}

/// Where an arm cannot reach (IK), in grey: the cells the section cuts.
fn draw_unreachable<const D: usize, DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    region: &Region<D>,
    v: &View<D>,
    legend: &mut Entries,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let Some(g) = &region.reachable else {
        return Ok(());
    };
    let (a, u) = (v.across, v.up);
    let h = 0.5 * g.cell_m;
    for k in (0..g.ok.len()).filter(|&k| !g.ok[k]) {
        let c = g.center(g.cell(k));
        if v.other().is_some_and(|o| (c[o] - v.cut[o]).abs() > h) {
            continue;
        }
        chart.draw_series(std::iter::once(Rectangle::new(
            [(c[a] - h, c[u] - h), (c[a] + h, c[u] + h)],
            BLACK.mix(0.12).filled(),
        )))?;
    }
    legend.push((Swatch::Fill(BLACK.mix(0.12)), "unreachable (IK)".into()));
    Ok(())
}

/// Region C and the obstacles: their true sections in the view's plane.
fn draw_sections<const D: usize, DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    region: &Region<D>,
    v: &View<D>,
    view: &Aabb<D>,
    legend: &mut Entries,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let (a, u) = (v.across, v.up);
    let runs = section_runs(
        region,
        v,
        (view.min[a], view.min[u]),
        (view.max[a], view.max[u]),
        if D == 2 { 320 } else { 240 },
    );
    chart.draw_series(runs.iter().map(|&(p, q, k)| {
        let color = if k == 2 { RED.mix(0.55) } else { RED.mix(0.09) };
        Rectangle::new([p, q], color.filled())
    }))?;
    legend.push((Swatch::Fill(RED.mix(0.12)), "contact region C".into()));
    legend.push((Swatch::Fill(RED.mix(0.55)), "obstacle (section)".into()));
    Ok(())
}

/// In 3-D, every obstacle as seen along the cut axis (its shadow: a ray along that axis
/// through the cell hits it), so that obstacles the cut misses show too.
fn draw_shadows<const D: usize, DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    scene: &Scene<D>,
    v: &View<D>,
    view: &Aabb<D>,
    legend: &mut Entries,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let Some(o) = v.other() else {
        return Ok(());
    };
    let (a, u) = (v.across, v.up);
    let axis = world_axis::<D>(o);
    let solids: Vec<_> = scene
        .obstacles
        .iter()
        .filter_map(|ob| ob.solid.world_box().map(|b| (&ob.solid, b)))
        .collect();
    let dark = RGBColor(150, 30, 30);
    // One obstacle at a time, translucent: where shadows overlap, it is darker.
    for (solid, (lo, hi)) in &solids {
        let seen = |p: Point<D>| {
            let mut from = lift(p, 0.0);
            from[axis] = lo[axis] - 1.0;
            let mut dir = [0.0; 3];
            dir[axis] = 1.0;
            u8::from(solid.ray_hits(from, dir, hi[axis] - lo[axis] + 2.0))
        };
        let shadows = runs_of(
            v,
            (view.min[a], view.min[u]),
            (view.max[a], view.max[u]),
            160,
            &seen,
        );
        chart.draw_series(
            shadows
                .iter()
                .map(|&(p, q, _)| Rectangle::new([p, q], dark.mix(0.15).filled())),
        )?;
    }
    legend.push((
        Swatch::Fill(dark.mix(0.15)),
        "obstacle seen along the cut".into(),
    ));
    Ok(())
}

/// The workspace bounds, outlined.
fn draw_bounds<const D: usize, DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    b: &Aabb<D>,
    v: &View<D>,
    legend: &mut Entries,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let (a, u) = (v.across, v.up);
    let bounds = [
        (b.min[a], b.min[u]),
        (b.max[a], b.min[u]),
        (b.max[a], b.max[u]),
        (b.min[a], b.max[u]),
        (b.min[a], b.min[u]),
    ];
    chart.draw_series(std::iter::once(PathElement::new(
        bounds.to_vec(),
        BLACK.mix(0.3).stroke_width(1),
    )))?;
    legend.push((Swatch::Line(BLACK.mix(0.3), 1), "workspace bounds".into()));
    Ok(())
}

/// The green of the planned path and the actuated goal.
const PATH_GREEN: RGBColor = RGBColor(20, 150, 60);

/// The RRT tree, light, and the chosen path, bold.
fn draw_tree_and_path<const D: usize, DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    plan: &Plan<D>,
    v: &View<D>,
    legend: &mut Entries,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let tree_color = RGBColor(230, 180, 40);
    chart.draw_series(plan.tree.edges().map(|(p, q)| {
        PathElement::new(vec![v.pt(p), v.pt(q)], tree_color.mix(0.45).stroke_width(1))
    }))?;
    legend.push((Swatch::Line(tree_color.to_rgba(), 2), "RRT tree".into()));
    chart.draw_series(std::iter::once(PathElement::new(
        plan.waypoints.iter().map(|&p| v.pt(p)).collect::<Vec<_>>(),
        PATH_GREEN.stroke_width(3),
    )))?;
    legend.push((
        Swatch::Line(PATH_GREEN.to_rgba(), 3),
        "planned path (X_a)".into(),
    ));
    Ok(())
}

/// The simulated base and tip traces (at most about 600 points each).
fn draw_traces<const D: usize, DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    plan: &Plan<D>,
    v: &View<D>,
    legend: &mut Entries,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let every = (plan.trajectory.len() / 600).max(1);
    let purple = RGBColor(140, 60, 170);
    chart.draw_series(std::iter::once(PathElement::new(
        plan.trajectory
            .iter()
            .step_by(every)
            .map(|r| v.pt(r.base))
            .collect::<Vec<_>>(),
        purple.stroke_width(2),
    )))?;
    legend.push((Swatch::Line(purple.to_rgba(), 2), "simulated base".into()));
    chart.draw_series(std::iter::once(PathElement::new(
        plan.trajectory
            .iter()
            .step_by(every)
            .map(|r| v.pt(r.tip))
            .collect::<Vec<_>>(),
        BLACK.mix(0.6).stroke_width(1),
    )))?;
    legend.push((Swatch::Line(BLACK.mix(0.6), 1), "simulated tip".into()));
    Ok(())
}

/// The part's final pose, as the simulation left it (a rope bends, a rod does not).
fn draw_final_part<const D: usize, DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    plan: &Plan<D>,
    v: &View<D>,
    legend: &mut Entries,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let blue = RGBColor(40, 80, 200);
    let segs: Vec<_> = plan
        .final_part
        .iter()
        .filter(|s| s.iter().flatten().all(|v| v.is_finite()))
        .collect();
    if !segs.is_empty() {
        chart.draw_series(
            segs.iter()
                .map(|s| PathElement::new(vec![v.pt(s[0]), v.pt(s[1])], blue.stroke_width(3))),
        )?;
        legend.push((
            Swatch::Line(blue.to_rgba(), 3),
            "final pose of the part".into(),
        ));
    }
    Ok(())
}

/// The markers: start, move out of C, pseudo goal and via points, actuated goal, goal tip
/// and the simulated final tip.
fn draw_markers<const D: usize, DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    scene: &Scene<D>,
    plan: &Plan<D>,
    v: &View<D>,
    legend: &mut Entries,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let mut add = |s: Swatch, t: &str| legend.push((s, t.into()));
    chart.draw_series(std::iter::once(Circle::new(
        v.pt(scene.start),
        6,
        BLACK.filled(),
    )))?;
    add(Swatch::Dot(BLACK.to_rgba()), "start");
    if let Some(e) = scene.escape {
        chart.draw_series(std::iter::once(Circle::new(
            v.pt(e),
            5,
            BLACK.mix(0.5).filled(),
        )))?;
        add(Swatch::Dot(BLACK.mix(0.5)), "move out of C");
    }
    let yellow = RGBColor(250, 200, 0);
    if let Some(c) = &plan.candidate {
        chart.draw_series(std::iter::once(Circle::new(v.pt(c.p), 7, yellow.filled())))?;
        add(Swatch::Dot(yellow.to_rgba()), "pseudo goal X_a(p)");
        if !c.via.is_empty() {
            let orange = RGBColor(240, 120, 20);
            chart.draw_series(
                c.via
                    .iter()
                    .map(|&w| Circle::new(v.pt(w), 5, orange.filled())),
            )?;
            add(Swatch::Dot(orange.to_rgba()), "via point");
        }
    }
    chart.draw_series(std::iter::once(Circle::new(
        v.pt(scene.goal_base),
        7,
        PATH_GREEN.filled(),
    )))?;
    add(Swatch::Dot(PATH_GREEN.to_rgba()), "actuated goal X_a(g)");
    chart.draw_series(std::iter::once(TriangleMarker::new(
        v.pt(scene.goal_tip),
        9,
        BLUE.filled(),
    )))?;
    add(Swatch::Triangle(BLUE.to_rgba()), "goal tip");
    if let Some(o) = &plan.outcome {
        if o.tip.iter().all(|v| v.is_finite()) {
            chart.draw_series(std::iter::once(Circle::new(v.pt(o.tip), 4, BLACK.filled())))?;
            add(Swatch::Dot(BLACK.to_rgba()), "simulated final tip");
        }
    }
    Ok(())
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
