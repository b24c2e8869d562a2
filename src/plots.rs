//! Plots as SVG text (plotters' SVG backend): the world map, paths over it, Pareto
//! projections and per-planner box plots. Pure functions of a world and run
//! records; the edges serve or embed the strings.
//!
//! Maps are drawn to scale: one metre is the same number of pixels on both axes,
//! and the picture grows with the world's bounds (within limits).

use pathlab_core::experiment::{pareto_fronts, Metric, MetricSet, METRICS};
use pathlab_core::geometry::{OrientedBox, Shape};
use pathlab_core::planners;
use pathlab_core::run::RunRecord;
use pathlab_core::world::World;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Why a plot could not be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlotError {
    /// Nothing stored to draw yet (no runs, or none successful); the message says
    /// of what.
    #[error("{0}")]
    NothingToPlot(String),
    /// The drawing backend failed.
    #[error("drawing failed: {0}")]
    Draw(String),
}

fn draw_err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError::Draw(format!("{e:?}"))
}

type Result<T> = std::result::Result<T, PlotError>;

/// Planner colours: fixed per registry position, so a planner has one colour in
/// every plot.
const PALETTE: [RGBColor; 12] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
    RGBColor(188, 189, 34),
    RGBColor(127, 127, 127),
    RGBColor(57, 59, 121),
    RGBColor(173, 73, 74),
];

/// The colour of a planner.
pub fn planner_colour(name: &str) -> RGBColor {
    let i = planners::names().position(|n| n == name).unwrap_or(7);
    PALETTE[i % PALETTE.len()]
}

/// The colour of a planner as `#rrggbb`, for HTML.
pub fn planner_colour_hex(name: &str) -> String {
    let RGBColor(r, g, b) = planner_colour(name);
    format!("#{r:02x}{g:02x}{b:02x}")
}

const OBSTACLE: RGBColor = RGBColor(181, 136, 84);
const WALL: RGBColor = RGBColor(110, 110, 110);

/// Pixels per metre and picture size for a world: about 60 px/m, the longer side
/// between 360 and 1000 px.
fn map_size(world: &World) -> (u32, u32, f64) {
    let [w, h] = world.bounds.extent();
    let long = w.max(h).max(1e-9);
    let scale = (60.0f64).clamp(360.0 / long, 1000.0 / long);
    let px = |m: f64| ((m * scale).round() as u32).max(60);
    // Room for the axis labels and the title.
    (px(w) + 70, px(h) + 70, scale)
}

/// A shape's outline in metres: a box's corners, or a circle as a 48-gon (for
/// drawing only).
fn outline(s: &Shape) -> Vec<(f64, f64)> {
    match s {
        Shape::Box(b) => box_corners(b),
        Shape::Circle(c) => (0..48)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 48.0;
                (
                    c.center[0] + c.radius * a.cos(),
                    c.center[1] + c.radius * a.sin(),
                )
            })
            .collect(),
    }
}

fn box_corners(b: &OrientedBox) -> Vec<(f64, f64)> {
    let (s, c) = b.yaw.sin_cos();
    let (hx, hy) = (b.size[0] / 2.0, b.size[1] / 2.0);
    [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
        .iter()
        .map(|&(x, y)| (b.center[0] + c * x - s * y, b.center[1] + s * x + c * y))
        .collect()
}

type MapChart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Draws the world (1 m grid, walls, obstacles, start, goal) into a chart whose
/// axes are metres on both sides.
fn world_chart<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, Shift>,
    world: &World,
    caption: &str,
) -> Result<MapChart<'a, 'b>> {
    let b = world.bounds;
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(28)
        .y_label_area_size(36)
        .build_cartesian_2d(b.min[0]..b.max[0], b.min[1]..b.max[1])
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(("sans-serif", 11))
        .draw()
        .map_err(draw_err)?;
    let grid = RGBColor(225, 225, 225);
    let lines_x = (b.min[0].ceil() as i64..=b.max[0].floor() as i64)
        .map(|x| vec![(x as f64, b.min[1]), (x as f64, b.max[1])]);
    let lines_y = (b.min[1].ceil() as i64..=b.max[1].floor() as i64)
        .map(|y| vec![(b.min[0], y as f64), (b.max[0], y as f64)]);
    chart
        .draw_series(lines_x.chain(lines_y).map(|l| PathElement::new(l, grid)))
        .map_err(draw_err)?;
    chart
        .draw_series(
            world
                .walls
                .iter()
                .map(|w| Polygon::new(outline(w), WALL.filled())),
        )
        .map_err(draw_err)?;
    chart
        .draw_series(
            world
                .obstacles
                .iter()
                .map(|o| Polygon::new(outline(o), OBSTACLE.filled())),
        )
        .map_err(draw_err)?;
    let (s, g) = (world.start, world.goal);
    chart
        .draw_series([
            Circle::new((s[0], s[1]), 6, GREEN.filled()),
            Circle::new((g[0], g[1]), 6, RED.filled()),
        ])
        .map_err(draw_err)?;
    chart
        .draw_series([
            Text::new("start", (s[0], s[1]), ("sans-serif", 12)),
            Text::new("goal", (g[0], g[1]), ("sans-serif", 12)),
        ])
        .map_err(draw_err)?;
    Ok(chart)
}

/// The most display cells along a side of an occupancy map's picture: larger maps
/// are drawn in blocks of k x k cells (the most blocking class of the block wins:
/// occupied, then unknown, then free), so that the SVG stays a few MB at most.
const MAP_DISPLAY_CELLS: usize = 800;

/// An occupancy map to scale (metres on both axes): occupied cells black, unknown
/// grey, free white; runs of equal cells along a row as one rectangle.
pub fn occupancy_svg(map: &pathlab_core::occupancy::OccupancyMap) -> Result<String> {
    let [x0, y0, x1, y1] = map.bounds();
    drawable_range(x0, x1)?;
    drawable_range(y0, y1)?;
    let k = map.width.max(map.height).div_ceil(MAP_DISPLAY_CELLS).max(1);
    let (cols, rows) = (map.width.div_ceil(k), map.height.div_ceil(k));
    // 0 free, 1 unknown, 2 occupied (at or above map_server's 65).
    let mut class = vec![0u8; cols * rows];
    for y in 0..map.height {
        for x in 0..map.width {
            let c = match map.at(x, y) {
                v if v < 0 => 1,
                v if v >= 65 => 2,
                _ => 0,
            };
            let slot = &mut class[(y / k) * cols + x / k];
            *slot = (*slot).max(c);
        }
    }
    let long = (x1 - x0).max(y1 - y0).max(1e-9);
    let scale = 900.0 / long;
    let (w, h) = (
        (((x1 - x0) * scale) as u32).max(60) + 70,
        (((y1 - y0) * scale) as u32).max(60) + 70,
    );
    let cell = map.resolution * k as f64;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let caption = format!(
            "{} ({} x {} cells of {} m)",
            map.name, map.width, map.height, map.resolution
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(28)
            .y_label_area_size(36)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .label_style(("sans-serif", 11))
            .draw()
            .map_err(draw_err)?;
        let unknown = RGBColor(190, 190, 190);
        let mut runs = Vec::new();
        for r in 0..rows {
            let row = &class[r * cols..(r + 1) * cols];
            let mut c = 0;
            while c < cols {
                let v = row[c];
                let start = c;
                while c < cols && row[c] == v {
                    c += 1;
                }
                if v > 0 {
                    let colour = if v == 2 { BLACK } else { unknown };
                    let (ax, ay) = (x0 + start as f64 * cell, y0 + r as f64 * cell);
                    let (bx, by) = ((x0 + c as f64 * cell).min(x1), (ay + cell).min(y1));
                    runs.push(Rectangle::new([(ax, ay), (bx, by)], colour.filled()));
                }
            }
        }
        chart.draw_series(runs).map_err(draw_err)?;
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

/// The world alone, to scale.
pub fn map_svg(world: &World) -> Result<String> {
    let (w, h, _) = map_size(world);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        world_chart(&root, world, &world.name)?;
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

/// One path over a world as given and over the same world mirrored across the
/// diagonal (two panels side by side, each with its caption): how the paper's
/// printed paths are checked against both frames.
pub fn path_in_both_frames_svg(
    world: &World,
    path: &[pathlab_core::geometry::Point],
    planner: &str,
    captions: [&str; 2],
) -> Result<String> {
    let (w, h, _) = map_size(world);
    let mirrored = world.mirrored();
    let line: Vec<(f64, f64)> = path.iter().map(|p| (p[0], p[1])).collect();
    let c = planner_colour(planner);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (2 * w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let panels = root.split_evenly((1, 2));
        for (area, (frame, caption)) in panels
            .iter()
            .zip([(world, captions[0]), (&mirrored, captions[1])])
        {
            let mut chart = world_chart(area, frame, caption)?;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    line.clone(),
                    c.stroke_width(3),
                )))
                .map_err(draw_err)?;
            chart
                .draw_series(line.iter().map(|&p| Circle::new(p, 3, c.filled())))
                .map_err(draw_err)?;
        }
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

/// One run over its world: the planned turning points thin, the executed
/// trajectory bold in the planner's colour, and a black cross where the run
/// ended; the caption says how it ended. What a failing run looks like.
pub fn run_svg(world: &World, run: &RunRecord) -> Result<String> {
    let (w, h, _) = map_size(world);
    let c = planner_colour(&run.planner);
    let caption = format!(
        "{} in {}, run {}: {} at {:.1} s",
        run.planner,
        world.name,
        run.run_index,
        run.outcome.name(),
        run.sim_time_s
    );
    let driven: Vec<(f64, f64)> = run.trajectory.iter().map(|s| (s[1], s[2])).collect();
    let planned: Vec<(f64, f64)> = run.path.iter().map(|p| (p[0], p[1])).collect();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let mut chart = world_chart(&root, world, &caption)?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                planned,
                c.mix(0.5).stroke_width(1),
            )))
            .map_err(draw_err)?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                driven.clone(),
                c.stroke_width(3),
            )))
            .map_err(draw_err)?;
        if let Some(&end) = driven.last() {
            chart
                .draw_series(std::iter::once(Cross::new(end, 7, BLACK.stroke_width(3))))
                .map_err(draw_err)?;
        }
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

/// A `--compare` as two scatters, one point per world: success and mean time
/// of successes, the published entry's (Gazebo's) along x and pathlab's along
/// y, each point's area by the runs behind it, and the line of agreement.
pub fn barn_comparison_svg(c: &pathlab_core::barn::compare::Comparison) -> Result<String> {
    if c.worlds.is_empty() {
        return Err(PlotError::NothingToPlot(format!(
            "no world was run by both pathlab and {}",
            c.published
        )));
    }
    let times: Vec<(f64, f64, usize)> = c
        .worlds
        .iter()
        .filter_map(|r| {
            Some((
                r.published.mean_time_s?,
                r.pathlab.mean_time_s?,
                r.pathlab.runs + r.published.runs,
            ))
        })
        .collect();
    let top_time = times.iter().map(|t| t.0.max(t.1)).fold(1.0f64, f64::max) * 1.08;
    let success: Vec<(f64, f64, usize)> = c
        .worlds
        .iter()
        .map(|r| {
            (
                r.published.success,
                r.pathlab.success,
                r.pathlab.runs + r.published.runs,
            )
        })
        .collect();
    let most = success.iter().map(|p| p.2).max().unwrap_or(1).max(1) as f64;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1000, 460)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let panels = root.split_evenly((1, 2));
        type Points<'a> = &'a [(f64, f64, usize)];
        let sets: [(&str, f64, Points); 2] = [
            ("success", 1.05, &success),
            ("mean time of successes (s)", top_time, &times),
        ];
        for (area, (what, top, points)) in panels.iter().zip(sets) {
            let low = if top > 1.5 { 0.0 } else { -0.05 };
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!(
                        "{what} per world: {} (Gazebo) and pathlab {}",
                        c.published, c.planner
                    ),
                    ("sans-serif", 14),
                )
                .margin(10)
                .x_label_area_size(34)
                .y_label_area_size(46)
                .build_cartesian_2d(low..top, low..top)
                .map_err(draw_err)?;
            chart
                .configure_mesh()
                .x_desc(format!("{} (published)", c.published))
                .y_desc(format!("pathlab {}", c.planner))
                .label_style(("sans-serif", 11))
                .light_line_style(RGBColor(240, 240, 240))
                .draw()
                .map_err(draw_err)?;
            chart
                .draw_series(LineSeries::new(
                    [(low, low), (top, top)],
                    RGBColor(160, 160, 160),
                ))
                .map_err(draw_err)?;
            let colour = planner_colour(&c.planner);
            chart
                .draw_series(points.iter().map(|&(x, y, runs)| {
                    let radius = (3.0 + 5.0 * (runs as f64 / most).sqrt()) as i32;
                    Circle::new((x, y), radius, colour.mix(0.55).filled())
                }))
                .map_err(draw_err)?;
        }
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

/// BARN's standing: every planner's success rate and mean score (on the
/// 2 t_opt scale) with their 95% intervals (Wilson's, and the seeded
/// bootstrap), the published entries of `comparisons` in black below them:
/// one row an entry, success on the left, score on the right. Rows rather
/// than a scatter, since the best entries crowd into one corner.
pub fn barn_standing_svg(
    report: &pathlab_core::barn::BarnReport,
    comparisons: &[pathlab_core::barn::compare::Comparison],
) -> Result<String> {
    struct Row {
        label: String,
        colour: RGBColor,
        published: bool,
        values: [(f64, Option<[f64; 2]>); 2],
    }
    let mut rows: Vec<Row> = report
        .summary
        .iter()
        .map(|s| Row {
            label: s.planner.clone(),
            colour: planner_colour(&s.planner),
            published: false,
            values: [(s.success, s.success_ci95), (s.mean_score, s.score_ci95)],
        })
        .collect();
    for c in comparisons {
        let label = format!("{} (published)", c.published);
        if rows.iter().any(|r| r.label == label) {
            continue;
        }
        let g = &c.overall.published;
        rows.push(Row {
            label,
            colour: BLACK,
            published: true,
            values: [
                (g.success, c.published_success_ci95),
                (g.mean_score, c.published_score_ci95),
            ],
        });
    }
    if rows.is_empty() {
        return Err(PlotError::NothingToPlot("no planner was run".into()));
    }
    let n = rows.len() as i32;
    let mut svg = String::new();
    {
        let height = 90 + 26 * rows.len() as u32;
        let root = SVGBackend::with_string(&mut svg, (1100, height)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let panels = root.split_evenly((1, 2));
        let axes = [
            ("success (95% Wilson)", 1.0),
            ("mean score, 2 t_opt scale (95% bootstrap)", 0.5),
        ];
        for (p, (area, (what, top))) in panels.iter().zip(axes).enumerate() {
            // From the lowest interval's tenth to the scale's top.
            let low = rows
                .iter()
                .map(|r| r.values[p].1.map_or(r.values[p].0, |ci| ci[0]))
                .fold(top, f64::min);
            let low = ((low * 10.0).floor() / 10.0).max(0.0);
            let high = top + (top - low) * 0.02;
            drawable_range(low, high)?;
            let labels: Vec<String> = rows.iter().map(|r| r.label.clone()).collect();
            let label_of = move |y: &i32| {
                usize::try_from(n - 1 - *y)
                    .ok()
                    .and_then(|i| labels.get(i).cloned())
                    .unwrap_or_default()
            };
            let mut chart = ChartBuilder::on(area)
                .caption(format!("BARN: {what}"), ("sans-serif", 14))
                .margin(10)
                .x_label_area_size(30)
                .y_label_area_size(150)
                .build_cartesian_2d(low..high, -1..n)
                .map_err(draw_err)?;
            chart
                .configure_mesh()
                .y_labels((n + 2) as usize)
                .y_label_formatter(&label_of)
                .disable_y_mesh()
                .label_style(("sans-serif", 12))
                .light_line_style(RGBColor(240, 240, 240))
                .draw()
                .map_err(draw_err)?;
            for (i, r) in rows.iter().enumerate() {
                let y = n - 1 - i as i32;
                let (value, ci) = r.values[p];
                if let Some([lo, hi]) = ci {
                    chart
                        .draw_series(std::iter::once(ErrorBar::new_horizontal(
                            y,
                            lo,
                            value,
                            hi,
                            r.colour.stroke_width(2),
                            8,
                        )))
                        .map_err(draw_err)?;
                }
                let style = if r.published {
                    WHITE.filled()
                } else {
                    r.colour.filled()
                };
                chart
                    .draw_series(std::iter::once(Circle::new((value, y), 5, style)))
                    .map_err(draw_err)?;
                chart
                    .draw_series(std::iter::once(Circle::new(
                        (value, y),
                        5,
                        r.colour.stroke_width(2),
                    )))
                    .map_err(draw_err)?;
            }
        }
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

/// BARN's difficulty plot: success and mean score per world against its
/// difficulty (reference length over the straight line), one series per
/// planner, side by side.
pub fn barn_difficulty_svg(report: &pathlab_core::barn::BarnReport) -> Result<String> {
    if report.worlds.is_empty() {
        return Err(PlotError::NothingToPlot("no BARN worlds were run".into()));
    }
    let (lo, hi) = padded(report.worlds.iter().map(|r| r.difficulty));
    let top_score = report
        .worlds
        .iter()
        .map(|r| r.mean_score)
        .fold(0.5f64, f64::max);
    let planners: Vec<&str> = report.summary.iter().map(|s| s.planner.as_str()).collect();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1100, 440)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let panels = root.split_evenly((1, 2));
        type Pick = fn(&pathlab_core::barn::BarnWorldRow) -> f64;
        let picks: [(&str, f64, Pick); 2] = [
            ("success", 1.05, |r| r.success),
            ("mean score", top_score * 1.05, |r| r.mean_score),
        ];
        for (area, (what, top, pick)) in panels.iter().zip(picks) {
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!("BARN: {what} per world by difficulty"),
                    ("sans-serif", 15),
                )
                .margin(10)
                .x_label_area_size(34)
                .y_label_area_size(46)
                .build_cartesian_2d(lo..hi, 0.0..top)
                .map_err(draw_err)?;
            chart
                .configure_mesh()
                .x_desc("reference path length / straight line")
                .y_desc(what)
                .label_style(("sans-serif", 11))
                .light_line_style(RGBColor(240, 240, 240))
                .draw()
                .map_err(draw_err)?;
            for (k, p) in planners.iter().enumerate() {
                let c = planner_colour(p);
                // Planners that score alike would hide one another: each series
                // sits a little apart along x (within ±1.5% of the axis).
                let shift = if planners.len() > 1 {
                    (k as f64 / (planners.len() - 1) as f64 - 0.5) * 0.03 * (hi - lo)
                } else {
                    0.0
                };
                let points: Vec<(f64, f64)> = report
                    .worlds
                    .iter()
                    .filter(|r| r.planner == *p)
                    .map(|r| (r.difficulty + shift, pick(r)))
                    .collect();
                chart
                    .draw_series(points.iter().map(|&q| Circle::new(q, 3, c.filled())))
                    .map_err(draw_err)?
                    .label(p.to_string())
                    .legend(move |(x, y)| Circle::new((x + 8, y), 4, c.filled()));
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerLeft)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 11))
                .draw()
                .map_err(draw_err)?;
        }
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

/// Every run's path (or executed trajectory) faint, each planner's best path by
/// the paper's rule (in `set`) bold, with a legend. `runs` may hold several
/// planners; only runs of `world` are drawn.
pub fn paths_svg(
    world: &World,
    runs: &[RunRecord],
    set: MetricSet,
    trajectory: bool,
) -> Result<String> {
    let runs: Vec<&RunRecord> = runs.iter().filter(|r| r.world == world.name).collect();
    if runs.is_empty() {
        return Err(PlotError::NothingToPlot(format!(
            "no stored runs in world {:?}",
            world.name
        )));
    }
    let owned: Vec<RunRecord> = runs.iter().map(|r| (*r).clone()).collect();
    let fronts = pareto_fronts(&owned, set);
    let line = |r: &RunRecord| -> Vec<(f64, f64)> {
        if trajectory && !r.trajectory.is_empty() {
            r.trajectory.iter().map(|t| (t[1], t[2])).collect()
        } else {
            r.path.iter().map(|p| (p[0], p[1])).collect()
        }
    };
    let (w, h, _) = map_size(world);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w + 150, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let what = if trajectory { "trajectories" } else { "paths" };
        let faint = faint_sample(&runs);
        let drawn = if faint.len() < runs.len() {
            format!("{} runs, {} drawn faint", runs.len(), faint.len())
        } else {
            format!("{} runs", runs.len())
        };
        let mut chart = world_chart(&root, world, &format!("{}: {what} ({drawn})", world.name))?;
        for r in &faint {
            let c = planner_colour(&r.planner);
            chart
                .draw_series(std::iter::once(PathElement::new(line(r), c.mix(0.25))))
                .map_err(draw_err)?;
        }
        for f in &fronts {
            let Some(best) = f.best else { continue };
            let Some(r) = runs
                .iter()
                .find(|r| r.planner == f.planner && r.run_index == best)
            else {
                continue;
            };
            let c = planner_colour(&f.planner);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    line(r),
                    c.stroke_width(3),
                )))
                .map_err(draw_err)?
                .label(format!("{} (best: run {best})", f.planner))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(3))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 12))
            .draw()
            .map_err(draw_err)?;
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

/// The most faint paths drawn per planner: beyond a few hundred they are one
/// smear, and drawing 10,000 made the experiment page take seconds.
pub const MAX_FAINT_PER_PLANNER: usize = 100;

/// Each planner's runs, thinned to [`MAX_FAINT_PER_PLANNER`] evenly spaced ones in
/// plan order (deterministic: the same runs give the same plot).
fn faint_sample<'a>(runs: &[&'a RunRecord]) -> Vec<&'a RunRecord> {
    let mut planners: Vec<&str> = Vec::new();
    for r in runs {
        if !planners.contains(&r.planner.as_str()) {
            planners.push(&r.planner);
        }
    }
    let mut out = Vec::new();
    for p in planners {
        let group: Vec<&RunRecord> = runs.iter().copied().filter(|r| r.planner == p).collect();
        let n = group.len();
        let k = n.min(MAX_FAINT_PER_PLANNER);
        out.extend((0..k).map(|i| group[i * n / k]));
    }
    out
}

/// Refuses an axis range plotters cannot draw: its tick loop never ends on an
/// infinite range (validated maps and worlds never have one; this is the last
/// guard).
fn drawable_range(lo: f64, hi: f64) -> Result<()> {
    if lo.is_finite() && hi.is_finite() && (hi - lo).is_finite() && hi > lo {
        Ok(())
    } else {
        Err(PlotError::Draw(format!(
            "the axis range {lo} to {hi} is not drawable"
        )))
    }
}

fn padded(values: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let lo = values.clone().fold(f64::INFINITY, f64::min);
    let hi = values.fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(1e-3 * hi.abs().max(1.0));
    (lo - pad, hi + pad)
}

/// The most runs whose points are numbered in a Pareto plot; beyond it the numbers
/// are one black smear (and half the page's bytes at 10,000 runs), so only the
/// front's members keep theirs.
pub const MAX_NUMBERED: usize = 100;

/// The most points off the front drawn in each Pareto projection (evenly spaced in
/// plan order); the front's members and the best are always drawn.
pub const MAX_OFF_FRONT: usize = 300;

/// The three 2-D projections of one (world, planner) group's solutions: every run
/// numbered (the front's only, past [`MAX_NUMBERED`] runs), the Pareto front's
/// members circled, the best one starred.
pub fn pareto_svg(
    runs: &[RunRecord],
    world: &str,
    planner: &str,
    set: MetricSet,
) -> Result<String> {
    let group: Vec<RunRecord> = runs
        .iter()
        .filter(|r| r.world == world && r.planner == planner)
        .cloned()
        .collect();
    let solutions: Vec<(u32, [f64; 3])> = group
        .iter()
        .filter_map(|r| Some((r.run_index, set.solution(r)?)))
        .collect();
    if solutions.is_empty() {
        return Err(PlotError::NothingToPlot(format!(
            "no successful runs of {planner:?} in world {world:?}"
        )));
    }
    let front = pareto_fronts(&group, set)
        .into_iter()
        .next()
        .expect("one group");
    let total = solutions.len();
    let (on, off): (Vec<_>, Vec<_>) = solutions
        .iter()
        .copied()
        .partition(|(i, _)| front.front.contains(i));
    let keep = off.len().min(MAX_OFF_FRONT);
    let mut drawn: Vec<(u32, [f64; 3])> = (0..keep).map(|k| off[k * off.len() / keep]).collect();
    drawn.extend(on);
    let title = if drawn.len() < total {
        format!(
            "{world} / {planner}: Pareto front ({} metrics; {total} runs, {} drawn)",
            set.name(),
            drawn.len()
        )
    } else {
        format!("{world} / {planner}: Pareto front ({} metrics)", set.name())
    };
    let safety = if set == MetricSet::Exact {
        "clearance (m)"
    } else {
        "safety (m)"
    };
    let labels = ["length (m)", "smoothness (rad)", safety];
    let pairs = [(0usize, 1usize), (1, 2), (0, 2)];
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1260, 440)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let root = root.titled(&title, ("sans-serif", 18)).map_err(draw_err)?;
        let colour = planner_colour(planner);
        for (area, (a, b)) in root.split_evenly((1, 3)).iter().zip(pairs) {
            let (x0, x1) = padded(solutions.iter().map(|(_, s)| s[a]));
            let (y0, y1) = padded(solutions.iter().map(|(_, s)| s[b]));
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!("{} vs {}", METRICS[b], METRICS[a]),
                    ("sans-serif", 14),
                )
                .margin(10)
                .x_label_area_size(34)
                .y_label_area_size(50)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(draw_err)?;
            chart
                .configure_mesh()
                .x_desc(labels[a])
                .y_desc(labels[b])
                .x_labels(5)
                .y_labels(5)
                .label_style(("sans-serif", 10))
                .light_line_style(RGBColor(240, 240, 240))
                .draw()
                .map_err(draw_err)?;
            for (i, s) in &drawn {
                let p = (s[a], s[b]);
                let on_front = front.front.contains(i);
                let style = if on_front {
                    colour.filled()
                } else {
                    colour.mix(0.35).filled()
                };
                chart
                    .draw_series(std::iter::once(Circle::new(p, 4, style)))
                    .map_err(draw_err)?;
                if on_front {
                    chart
                        .draw_series(std::iter::once(Circle::new(p, 7, BLACK.stroke_width(1))))
                        .map_err(draw_err)?;
                }
                if front.best == Some(*i) {
                    chart
                        .draw_series(std::iter::once(Cross::new(p, 9, RED.stroke_width(2))))
                        .map_err(draw_err)?;
                }
                if on_front || total <= MAX_NUMBERED {
                    chart
                        .draw_series(std::iter::once(Text::new(
                            i.to_string(),
                            p,
                            ("sans-serif", 10),
                        )))
                        .map_err(draw_err)?;
                }
            }
        }
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

/// Box plots of one metric per planner in one world (successful runs), with the
/// oracle's length as a line on the length plot.
pub fn metrics_svg(
    runs: &[RunRecord],
    world: &str,
    metric: Metric,
    set: MetricSet,
    oracle: Option<f64>,
) -> Result<String> {
    let k = metric.slot();
    let mut planners: Vec<String> = Vec::new();
    for r in runs.iter().filter(|r| r.world == world) {
        if !planners.contains(&r.planner) {
            planners.push(r.planner.clone());
        }
    }
    let values: Vec<Vec<f64>> = planners
        .iter()
        .map(|p| {
            runs.iter()
                .filter(|r| r.world == world && r.planner == *p)
                .filter_map(|r| set.solution(r).map(|s| s[k]))
                .collect()
        })
        .collect();
    if values.iter().all(|v| v.is_empty()) {
        return Err(PlotError::NothingToPlot(format!(
            "no successful runs in world {world:?}"
        )));
    }
    let all = values
        .iter()
        .flatten()
        .copied()
        .chain(oracle.filter(|_| k == 0));
    let (lo, hi) = padded(all);
    let mut svg = String::new();
    {
        let width = (160 + 110 * planners.len() as u32).max(420);
        let root = SVGBackend::with_string(&mut svg, (width, 420)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let unit = if k == 1 { "rad" } else { "m" };
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("{world}: {metric} per planner ({} metrics)", set.name()),
                ("sans-serif", 16),
            )
            .margin(12)
            .x_label_area_size(34)
            .y_label_area_size(56)
            .build_cartesian_2d(planners[..].into_segmented(), lo as f32..hi as f32)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .y_desc(format!("{metric} ({unit})"))
            .x_label_formatter(&|v| match v {
                SegmentValue::CenterOf(p) | SegmentValue::Exact(p) => p.to_string(),
                SegmentValue::Last => String::new(),
            })
            .label_style(("sans-serif", 11))
            .light_line_style(RGBColor(240, 240, 240))
            .draw()
            .map_err(draw_err)?;
        for (p, v) in planners.iter().zip(&values) {
            if v.is_empty() {
                continue;
            }
            let q = plotters::data::Quartiles::new(v);
            let c = planner_colour(p);
            chart
                .draw_series(std::iter::once(
                    Boxplot::new_vertical(SegmentValue::CenterOf(p), &q)
                        .width(36)
                        .whisker_width(0.5)
                        .style(c.stroke_width(2)),
                ))
                .map_err(draw_err)?;
        }
        if let (0, Some(o)) = (k, oracle) {
            let o = o as f32;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![
                        (SegmentValue::Exact(&planners[0]), o),
                        (SegmentValue::Last, o),
                    ],
                    RED.stroke_width(2),
                )))
                .map_err(draw_err)?
                .label(format!("oracle {:.3} m", o))
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], RED.stroke_width(2)));
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 12))
                .draw()
                .map_err(draw_err)?;
        }
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;
    use pathlab_core::experiment::Experiment;
    use pathlab_core::run::Params;

    fn parse(svg: &str) -> roxmltree::Document<'_> {
        roxmltree::Document::parse(svg).expect("well-formed SVG")
    }

    #[test]
    fn an_infinite_axis_is_refused_not_drawn() {
        assert!(drawable_range(-1.0, 1.0).is_ok());
        for (lo, hi) in [
            (0.0, f64::INFINITY),
            (f64::NEG_INFINITY, 0.0),
            (-f64::MAX, f64::MAX),
            (1.0, 1.0),
        ] {
            assert!(drawable_range(lo, hi).is_err(), "{lo} {hi}");
        }
        // A map past the validated bounds, built by hand: an error, at once.
        let map = pathlab_core::occupancy::OccupancyMap {
            name: "far".into(),
            resolution: 1e308,
            origin: [0.0, 0.0, 0.0],
            width: 10,
            height: 1,
            data: vec![0; 10],
        };
        assert!(map.validate().is_err(), "the service never stores it");
        assert!(occupancy_svg(&map).is_err());
    }

    #[test]
    fn every_planner_has_its_own_colour() {
        let colours: Vec<String> = planners::names().map(planner_colour_hex).collect();
        let mut distinct = colours.clone();
        distinct.sort();
        distinct.dedup();
        assert_eq!(distinct.len(), colours.len(), "{colours:?}");
    }

    #[test]
    fn the_standing_plot_has_a_row_per_entry_in_order_of_value() {
        let summary = |planner: &str, success: f64, score: f64| pathlab_core::barn::BarnSummary {
            planner: planner.into(),
            worlds: 1,
            runs: 10,
            success,
            collision: 0.0,
            timeout: 1.0 - success,
            other: 0.0,
            mean_time_s: Some(8.0),
            mean_score: score,
            success_ci95: Some([success - 0.2, success.min(0.95) + 0.05]),
            score_ci95: Some([score - 0.05, score + 0.01]),
            step_p50_ms: None,
            step_p99_ms: None,
            real_time: None,
        };
        let report = pathlab_core::barn::BarnReport {
            runs: Vec::new(),
            summary: vec![summary("astar", 1.0, 0.49), summary("dwa", 0.5, 0.2)],
            worlds: Vec::new(),
            failures: Vec::new(),
        };
        let svg = barn_standing_svg(&report, &[]).unwrap();
        let doc = parse(&svg);
        let texts: Vec<&str> = doc.descendants().filter_map(|n| n.text()).collect();
        assert!(
            texts.iter().any(|t| t.trim() == "astar") && texts.iter().any(|t| t.trim() == "dwa")
        );
        // Each entry is a disc (the interval's mark, the filled disc and its
        // ring drawn on one point) in each panel, astar's first.
        let mut circles: Vec<(f64, f64)> = doc
            .descendants()
            .filter(|n| n.has_tag_name("circle"))
            .map(|n| {
                let at = |a: &str| n.attribute(a).unwrap().parse::<f64>().unwrap();
                (at("cx"), at("cy"))
            })
            .collect();
        circles.dedup();
        assert_eq!(circles.len(), 2 * 2, "{circles:?}");
        let (astar, dwa) = (circles[0], circles[1]);
        assert!(astar.1 < dwa.1, "astar's row is above dwa's");
        assert!(astar.0 > dwa.0, "a success of 1.0 lies right of 0.5");
        // The score panel is the right half: its discs lie there, in order too.
        let (astar, dwa) = (circles[2], circles[3]);
        assert!(astar.0 > 550.0 && dwa.0 > 550.0 && astar.0 > dwa.0);
        assert!(barn_standing_svg(
            &pathlab_core::barn::BarnReport {
                summary: Vec::new(),
                ..report
            },
            &[]
        )
        .is_err());
    }

    #[test]
    fn map_is_to_scale_and_grows_with_the_world() {
        let easy = pathlab_core::world::builtin("easy").unwrap();
        let svg = map_svg(&easy).unwrap();
        let doc = parse(&svg);
        let root = doc.root_element();
        assert_eq!(root.tag_name().name(), "svg");
        let w: f64 = root.attribute("width").unwrap().parse().unwrap();
        let h: f64 = root.attribute("height").unwrap().parse().unwrap();
        // 12 m x 12 m at 60 px/m, plus the label margins.
        assert!((w - (12.03 * 60.0 + 70.0)).abs() < 2.0, "{w}");
        assert!((w - h).abs() < 2.0);
        let boxes = easy.obstacles.len() + easy.walls.len();
        let polygons = doc
            .descendants()
            .filter(|n| n.has_tag_name("polygon"))
            .count();
        assert_eq!(polygons, boxes);
        let mut small = easy.clone();
        small.bounds.min = [-5.0, -5.0];
        small.bounds.max = [5.0, 0.0];
        small.walls.clear();
        small.obstacles.clear();
        small.start = [-4.0, -4.0];
        small.goal = [4.0, -1.0];
        let doc2 = map_svg(&small).unwrap();
        let r = parse(&doc2);
        let w2: f64 = r
            .root_element()
            .attribute("width")
            .unwrap()
            .parse()
            .unwrap();
        let h2: f64 = r
            .root_element()
            .attribute("height")
            .unwrap()
            .parse()
            .unwrap();
        assert!(
            ((w2 - 70.0) / (h2 - 70.0) - 2.0).abs() < 0.02,
            "{w2} x {h2}"
        );
    }

    #[test]
    fn run_plots_parse_and_mark_the_best() {
        let e = Experiment {
            worlds: vec![pathlab_core::world::builtin("easy").unwrap()],
            planners: vec!["astar".into(), "fringe".into()],
            runs: 3,
            seed: 2,
            seeds: Vec::new(),
            params: Params::default(),
        };
        let runs = e.run(1, |_| {}).unwrap();
        let world = &e.worlds[0];
        for trajectory in [false, true] {
            let svg = paths_svg(world, &runs, MetricSet::Paper, trajectory).unwrap();
            let doc = parse(&svg);
            let text: String = doc.descendants().filter_map(|n| n.text()).collect();
            assert!(text.contains("astar (best: run"), "{text}");
            assert!(text.contains("fringe (best: run"));
        }
        let svg = pareto_svg(&runs, "easy", "astar", MetricSet::Exact).unwrap();
        let doc = parse(&svg);
        let labels: Vec<&str> = doc
            .descendants()
            .filter_map(|n| n.text())
            .map(str::trim)
            .collect();
        for i in ["0", "1", "2"] {
            assert!(labels.contains(&i), "run {i} numbered: {labels:?}");
        }
        let svg =
            metrics_svg(&runs, "easy", Metric::Length, MetricSet::Paper, Some(13.04)).unwrap();
        let text: String = parse(&svg).descendants().filter_map(|n| n.text()).collect();
        assert!(text.contains("oracle 13.040 m"));
        assert!(metrics_svg(&runs, "nowhere", Metric::Length, MetricSet::Paper, None).is_err());
        assert!(paths_svg(
            &pathlab_core::world::builtin("hard").unwrap(),
            &runs,
            MetricSet::Paper,
            false
        )
        .is_err());
        assert!(pareto_svg(&runs, "easy", "psod", MetricSet::Paper).is_err());
    }
}
