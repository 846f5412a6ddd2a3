//! `dsm landscape graph`: the disconnectivity graph of a landscape database
//! drawn as PNG with `plotters`. The tree and its layout come from
//! `dsm::landscape::disconnectivity`; this file only draws its segments and
//! labels. Other commands (e.g. a cylinder survey) call [`draw`] with their own
//! [`GraphStyle`].

use std::path::{Path, PathBuf};

use dsm::landscape::disconnectivity::{build, ClusterKey, Graph, GraphOptions};
use dsm::landscape::Database;
use dsm::{DsmError, Result};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Arguments of `dsm landscape`.
#[derive(clap::Args, Debug)]
pub struct LandscapeArgs {
    #[command(subcommand)]
    command: LandscapeCommand,
}

#[derive(clap::Subcommand, Debug)]
enum LandscapeCommand {
    /// Draw the disconnectivity graph of a database directory (minima.csv,
    /// transition_states.csv) as PNG: global minimum red, minima with 0 dimples
    /// (an unbuckled branch) blue, others black, leaves labelled by `label`.
    Graph(GraphArgs),
    /// The lowest route (minimax path through transition states) between two
    /// sets of minima, with the barrier from each end: every barrier read
    /// off the database graph (`dsm::landscape::barriers::lowest_route`).
    Route(RouteArgs),
}

#[derive(clap::Args, Debug)]
struct RouteArgs {
    /// Database directory.
    #[arg(long)]
    db: PathBuf,
    /// First set: labels (e.g. `0`, `1x9`) or `#id`, comma-separated.
    #[arg(long, value_delimiter = ',', required = true)]
    from: Vec<String>,
    /// Second set, as --from.
    #[arg(long, value_delimiter = ',', required = true)]
    to: Vec<String>,
}

#[derive(clap::Args, Debug)]
struct GraphArgs {
    /// Database directory (as written by `dsm::landscape::Database::save`).
    #[arg(long, value_name = "DIR")]
    db: PathBuf,
    /// Output PNG file.
    #[arg(long, value_name = "FILE.png")]
    out: PathBuf,
    /// Number of energy levels (>= 2), evenly spaced from the lowest minimum to the top.
    #[arg(long, value_name = "N", default_value_t = 20)]
    levels: usize,
    /// Top level (E_r); default: the highest transition state.
    #[arg(long, value_name = "E", allow_negative_numbers = true)]
    top: Option<f64>,
    /// Draw as one leaf the minima (with the same key) whose interconversion barriers are both below DE (E_r).
    #[arg(long, value_name = "DE")]
    cluster_below: Option<f64>,
    /// Which minima may share a cluster: dimples, label or any.
    #[arg(long, value_name = "KEY", default_value = "dimples")]
    cluster_key: String,
    /// Also draw minima with no transition state below the top (on the right).
    #[arg(long)]
    include_isolated: bool,
    /// Put the lowest branch of every node in the middle.
    #[arg(long)]
    centre_lowest: bool,
}

/// How leaves are coloured and labelled, and the picture's size and title.
pub struct GraphStyle<'a> {
    /// Colour of the leaf whose representative minimum has this id.
    pub color_of: Box<dyn Fn(usize) -> RGBColor + 'a>,
    /// Label of the leaf whose representative minimum has this id (a cluster
    /// of k > 1 minima gets " (k)" appended by [`draw`]).
    pub label_of: Box<dyn Fn(usize) -> String + 'a>,
    /// Caption above the graph.
    pub title: String,
    /// Picture size in pixels.
    pub size: (u32, u32),
}

impl<'a> GraphStyle<'a> {
    /// The default style: the global minimum red, minima with 0 dimples blue,
    /// others black; labels are the minima's `label` column.
    pub fn from_database(db: &'a Database, title: impl Into<String>) -> Self {
        let global = db
            .minima()
            .iter()
            .min_by(|a, b| a.energy_r.total_cmp(&b.energy_r))
            .map(|m| m.id);
        Self {
            color_of: Box::new(move |id| {
                if Some(id) == global {
                    RED
                } else if db.minima()[id].dimples == 0 {
                    BLUE
                } else {
                    BLACK
                }
            }),
            label_of: Box::new(move |id| db.minima()[id].label.clone()),
            title: title.into(),
            size: (1000, 700),
        }
    }
}

/// Runs `dsm landscape …`.
pub fn run(args: &LandscapeArgs) -> Result<()> {
    match &args.command {
        LandscapeCommand::Graph(a) => graph(a),
        LandscapeCommand::Route(a) => route(a),
    }
}

/// The minima a selector list names: `#id` or every minimum with that label.
fn select(db: &Database, flag: &str, sel: &[String]) -> Result<Vec<usize>> {
    let mut ids = Vec::new();
    for s in sel {
        let s = s.trim();
        let found: Vec<usize> = match s.strip_prefix('#') {
            Some(n) => {
                let id: usize = n.parse().map_err(|_| {
                    DsmError::invalid(format!("{flag} {}: not a minimum id", dsm::limits::echo(s)))
                })?;
                if id >= db.minima().len() {
                    return Err(DsmError::invalid(format!(
                        "{flag} #{id}: the database has minima 0 to {}",
                        db.minima().len().saturating_sub(1)
                    )));
                }
                vec![id]
            }
            None => db
                .minima()
                .iter()
                .filter(|m| m.label == s)
                .map(|m| m.id)
                .collect(),
        };
        if found.is_empty() {
            return Err(DsmError::invalid(format!(
                "{flag} {}: no minimum has this label",
                dsm::limits::echo(s)
            )));
        }
        ids.extend(found);
    }
    ids.sort_unstable();
    ids.dedup();
    Ok(ids)
}

fn route(a: &RouteArgs) -> Result<()> {
    if !a.db.join("minima.csv").exists() {
        return Err(DsmError::invalid(format!(
            "{}: no minima.csv (not a landscape database)",
            a.db.display()
        )));
    }
    let db = Database::open_read_only(&a.db)?;
    let from = select(&db, "--from", &a.from)?;
    let to = select(&db, "--to", &a.to)?;
    let Some(r) = dsm::landscape::barriers::lowest_route(&db, &from, &to) else {
        return Err(DsmError::invalid(format!(
            "no route joins {} and {} in {} (not connected)",
            a.from.join(","),
            a.to.join(","),
            a.db.display()
        )));
    };
    let m = db.minima();
    let (i, j) = (r.from(), r.to());
    println!("top,saddle,from,from_label,from_energy_r,barrier_from,to,to_label,to_energy_r,barrier_to,minima,transition_states");
    let join = |v: &[usize]| {
        v.iter()
            .map(|k| k.to_string())
            .collect::<Vec<_>>()
            .join(" ")
    };
    println!(
        "{:.8},{},{i},{},{:.8},{:.8},{j},{},{:.8},{:.8},{},{}",
        r.energy,
        r.saddle.map_or(String::new(), |t| t.to_string()),
        m[i].label,
        m[i].energy_r,
        r.energy - m[i].energy_r,
        m[j].label,
        m[j].energy_r,
        r.energy - m[j].energy_r,
        join(&r.minima),
        join(&r.transition_states)
    );
    Ok(())
}

fn graph(a: &GraphArgs) -> Result<()> {
    if !a.db.join("minima.csv").exists() {
        return Err(DsmError::invalid(format!(
            "{}: no minima.csv (not a landscape database)",
            a.db.display()
        )));
    }
    let cluster_key = match a.cluster_key.as_str() {
        "dimples" => ClusterKey::Dimples,
        "label" => ClusterKey::Label,
        "any" => ClusterKey::Any,
        k => {
            return Err(DsmError::invalid(format!(
                "--cluster-key '{k}': expected dimples, label or any"
            )))
        }
    };
    let db = Database::open_read_only(&a.db)?;
    let opts = GraphOptions {
        levels: a.levels,
        top: a.top,
        cluster_below: a.cluster_below,
        cluster_key,
        include_isolated: a.include_isolated,
        centre_lowest: a.centre_lowest,
    };
    let g = build(&db, &opts)?;
    let style = GraphStyle::from_database(&db, format!("{}", a.db.display()));
    draw(&a.out, &g, &style)?;
    eprintln!(
        "dsm: landscape graph: {} minima, {} transition states, {} leaves, {} isolated{}, {} above the top -> {}",
        db.minima().len(),
        db.transition_states().len(),
        g.leaves().len(),
        g.isolated.len(),
        if a.include_isolated { "" } else { " (not drawn)" },
        g.above_top.len(),
        a.out.display()
    );
    Ok(())
}

/// Draws `g` to the PNG file `path`: energy axis E_r on the left, every
/// segment of [`Graph::segments`] (leaf segments in the leaf's colour, the
/// rest black), and each leaf's label below its end, rotated.
pub fn draw(path: &Path, g: &Graph, style: &GraphStyle) -> Result<()> {
    draw_inner(path, g, style)
        .map_err(|e| DsmError::invalid(format!("cannot draw {}: {e}", path.display())))
}

fn draw_inner(
    path: &Path,
    g: &Graph,
    style: &GraphStyle,
) -> std::result::Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::new(path, style.size).into_drawing_area();
    root.fill(&WHITE)?;
    let leaves = g.leaves();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for n in &g.nodes {
        lo = lo.min(n.bottom);
        hi = hi.max(n.top);
    }
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    if hi <= lo {
        hi = lo + 1.0;
    }
    let pad = 0.04 * (hi - lo);
    let n_leaves = leaves.len().max(1) as f64;
    let mut caption = style.title.clone();
    let drawn: std::collections::HashSet<usize> = g
        .nodes
        .iter()
        .filter(|n| n.children.is_empty() && n.minima.len() == 1)
        .map(|n| n.minima[0])
        .collect();
    let hidden = g.isolated.iter().filter(|i| !drawn.contains(i)).count();
    if hidden > 0 {
        caption.push_str(&format!(" ({hidden} isolated minima not shown)"));
    }
    if !g.above_top.is_empty() {
        caption.push_str(&format!(" ({} minima above the top)", g.above_top.len()));
    }
    // leaves' labels hang below their ends: room below the lowest one
    let label_room = if leaves.len() <= 80 {
        0.12 * (hi - lo)
    } else {
        0.0
    };
    let mut ch = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(5)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.5..n_leaves - 0.5, (lo - pad - label_room)..(hi + pad))?;
    ch.configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .light_line_style(WHITE)
        .y_label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 18))
        .y_desc("E_r")
        .draw()?;
    for s in g.segments() {
        let c = s.minimum.map_or(BLACK, |m| (style.color_of)(m));
        ch.draw_series(LineSeries::new(vec![s.from, s.to], c.stroke_width(2)))?;
    }
    if leaves.len() <= 80 {
        let size = if leaves.len() <= 30 { 14 } else { 10 };
        for &i in &leaves {
            let n = &g.nodes[i];
            let Some(m) = n.minimum else { continue };
            let mut label = (style.label_of)(m);
            if n.minima.len() > 1 {
                label.push_str(&format!(" ({})", n.minima.len()));
            }
            let font = ("sans-serif", size)
                .into_font()
                .transform(FontTransform::Rotate90)
                .color(&(style.color_of)(m))
                .pos(Pos::new(HPos::Left, VPos::Center));
            ch.draw_series(std::iter::once(
                EmptyElement::at((n.x, n.bottom)) + Text::new(label, (0, 6), font),
            ))?;
        }
    }
    root.present()?;
    Ok(())
}
