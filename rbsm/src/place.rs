//! Placing a scene on its lattice: the sources, loads, snapshots, probes and strips put on
//! blocks (and in steps), with the problems only the lattice shows (a point with no block, two
//! sources on one DOF, a strip too short or too large for the strip format).

use super::check::{Bounds, PlannedLoad, PlannedProbe, PlannedSnapshot, PlannedStrip};
use super::error::Problem;
use super::lattice::{Edge, Lattice};
use super::scene::{Direction, LoadMode, SceneFile, StripSection};
use super::source::{Prescribed, Pulse};

/// The largest strip recording, bytes.
pub const MAX_STRIP_BYTES: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;

/// Sources, loads and outputs on blocks.
pub struct Placed {
    /// Prescribed pulses.
    pub sources: Vec<Prescribed>,
    /// Loads.
    pub loads: Vec<PlannedLoad>,
    /// Snapshots.
    pub snapshots: Vec<PlannedSnapshot>,
    /// Probes.
    pub probes: Vec<PlannedProbe>,
    /// Strips.
    pub strips: Vec<PlannedStrip>,
}

/// The outermost blocks along an edge: the first row (bottom), last row (top), or each row's
/// first (left) or last (right) block. With several kinds of block the rows are taken by
/// height instead: the blocks whose bottom (top) is lowest (highest), or at each height of
/// centroids the leftmost (rightmost) block, ordered by height.
pub fn edge_blocks(lat: &Lattice, edge: Edge) -> Vec<usize> {
    if lat.kinds.len() > 1 {
        return edge_blocks_by_height(lat, edge);
    }
    match edge {
        Edge::Bottom => lat
            .rows
            .first()
            .map(|r| (r.start..r.start + r.len).collect())
            .unwrap_or_default(),
        Edge::Top => lat
            .rows
            .last()
            .map(|r| (r.start..r.start + r.len).collect())
            .unwrap_or_default(),
        Edge::Left => lat.rows.iter().map(|r| r.start).collect(),
        Edge::Right => lat.rows.iter().map(|r| r.start + r.len - 1).collect(),
    }
}

fn edge_blocks_by_height(lat: &Lattice, edge: Edge) -> Vec<usize> {
    let tol = 1e-9 * lat.half[0].hypot(lat.half[1]);
    let n = lat.len();
    match edge {
        Edge::Bottom | Edge::Top => {
            let side = |b: usize| {
                let k = lat.kind_of(b);
                if edge == Edge::Bottom {
                    lat.y[b] + k.lo[1]
                } else {
                    -(lat.y[b] + k.hi[1])
                }
            };
            let low = (0..n).map(side).fold(f64::INFINITY, f64::min);
            let mut v: Vec<usize> = (0..n).filter(|&b| side(b) <= low + tol).collect();
            v.sort_by(|&a, &b| lat.x[a].total_cmp(&lat.x[b]));
            v
        }
        Edge::Left | Edge::Right => {
            let mut order: Vec<usize> = (0..n).collect();
            order.sort_by(|&a, &b| {
                lat.y[a]
                    .total_cmp(&lat.y[b])
                    .then(lat.x[a].total_cmp(&lat.x[b]))
            });
            let mut v: Vec<usize> = Vec::new();
            let mut k = 0;
            while k < order.len() {
                let mut e = k;
                while e + 1 < order.len() && lat.y[order[e + 1]] - lat.y[order[k]] <= tol {
                    e += 1;
                }
                v.push(if edge == Edge::Left {
                    order[k]
                } else {
                    order[e]
                });
                k = e + 1;
            }
            v
        }
    }
}

/// Places the sources, loads and outputs of `scene` on `lattice` (time step `dt`, `steps`
/// steps), pushing each problem onto `p`; a source with a problem already in `p` is not
/// reported again for having no block.
pub fn place(
    scene: &SceneFile,
    bounds: &Bounds,
    lattice: &Lattice,
    dt: f64,
    steps: usize,
    kind_names: &[String],
    p: &mut Vec<Problem>,
) -> Placed {
    let d = &scene.domain;
    let o = &scene.output;
    let inside = |q: [f64; 2]| bounds.contains(q);
    let bad_source: Vec<bool> = (0..scene.source.len())
        .map(|i| {
            p.iter()
                .any(|q| q.field.starts_with(&format!("source[{i}]")))
        })
        .collect();
    let mut sources = Vec::new();
    for (i, s) in scene.source.iter().enumerate() {
        let blocks: Vec<usize> = match (s.at, s.region) {
            (Some(a), None) => lattice.nearest(a).into_iter().collect(),
            (None, Some(r)) => (0..lattice.len())
                .filter(|&n| {
                    let (x, y) = (lattice.x[n], lattice.y[n]);
                    x >= r.x[0] && x <= r.x[1] && y >= r.y[0] && y <= r.y[1]
                })
                .collect(),
            _ => Vec::new(),
        };
        if blocks.is_empty() && !bad_source[i] {
            p.push(Problem::new(
                format!("source[{i}]"),
                "no block of the lattice is there",
            ));
        }
        sources.push(Prescribed {
            blocks,
            component: s.component,
            pulse: Pulse {
                amplitude: s.amplitude,
                omega: s.omega,
            },
            hold: s.hold,
        });
    }
    for (a, sa) in sources.iter().enumerate() {
        for (b, sb) in sources.iter().enumerate().skip(a + 1) {
            if sa.component == sb.component && sa.blocks.iter().any(|n| sb.blocks.contains(n)) {
                p.push(Problem::new(
                    format!("source[{b}]"),
                    format!(
                        "prescribes {} of a block that source[{a}] already prescribes",
                        sb.component.name()
                    ),
                ));
            }
        }
    }
    let loads: Vec<PlannedLoad> = scene
        .load
        .iter()
        // A load without an edge (or on a face) is reported by the check.
        .filter_map(|l| {
            let blocks = edge_blocks(lattice, l.edge?);
            let n = blocks.len().max(1) as f64;
            Some(PlannedLoad {
                blocks,
                per_block: {
                    let f = l.force_xyz();
                    [f[0] / n, f[1] / n]
                },
                mode: l.mode,
                start_static: l.mode == LoadMode::Released || l.start_static.unwrap_or(true),
            })
        })
        .collect();
    let size = [d.width, d.height];
    let default_cells = |h: f64, len: f64| ((len / h).round() as usize).clamp(2, 2000);
    let snapshots = o
        .snapshot
        .iter()
        .map(|s| PlannedSnapshot {
            step: ((s.time / dt).round() as usize).min(steps),
            time: ((s.time / dt).round() as usize).min(steps) as f64 * dt,
            field: s.field,
            cells: s.cells.unwrap_or([
                default_cells(lattice.half[0], size[0]),
                default_cells(lattice.half[1], size[1]),
            ]),
            fronts: s.fronts,
        })
        .collect();
    let mut probes = Vec::new();
    for (i, pr) in o.probe.iter().enumerate() {
        match lattice.nearest(pr.at) {
            Some(block) => probes.push(PlannedProbe {
                name: pr.name.clone(),
                block,
                every: pr.every.unwrap_or(1),
            }),
            None if inside(pr.at) => p.push(Problem::new(
                format!("output.probe[{i}].at"),
                "no block of the lattice is near this point",
            )),
            None => {}
        }
    }
    let mut strips = Vec::new();
    for (i, s) in o.strip.iter().enumerate() {
        let through = s.through.or_else(|| {
            sources
                .first()
                .and_then(|src| src.blocks.first())
                .map(|&n| [lattice.x[n], lattice.y[n]])
        });
        let Some(through) = through else { continue };
        let line = lattice.strip_line(through, s.direction == Direction::Horizontal);
        let kind_of = |n: usize| lattice.row_of_block(n).kind;
        let names =
            (lattice.kinds.len() > 1).then_some((kind_names, &kind_of as &dyn Fn(usize) -> u16));
        strips.push(plan_strip(i, s, line, names, (dt, steps), 3, p));
    }
    Placed {
        sources,
        loads,
        snapshots,
        probes,
        strips,
    }
}

/// A cell's block names by kind, and the kind of a block (by flat index).
pub type KindNames<'a> = (&'a [String], &'a dyn Fn(usize) -> u16);

/// The `i`-th `[[output.strip]]`, `spec`, planned over `line` (its blocks ordered along the
/// line and the one kind it keeps, [`Lattice::strip_line`]), recording `values` f64 per block
/// and sample (3 in 2D, 6 in 3D) from `time` = (Δt in s, steps); for a cell, `kinds` gives the
/// names of its kinds of block and the kind of every block, which the strip's header names. The
/// strip format's limits (size, blocks, samples) are checked into `p`.
pub fn plan_strip(
    i: usize,
    spec: &StripSection,
    (blocks, kind): (Vec<usize>, Option<u16>),
    kinds: Option<KindNames<'_>>,
    (dt, steps): (f64, usize),
    values: usize,
    p: &mut Vec<Problem>,
) -> PlannedStrip {
    use continuumnize_formats::strips::{MIN_BLOCKS, MIN_TIMES};
    // 0 is reported by the scene's check; the plan goes on (to collect every problem) as if 1.
    let every = spec.every.unwrap_or(1).max(1);
    let start_step = (spec.start.unwrap_or(0.0) / dt).round() as usize;
    let samples = (steps.saturating_sub(start_step)) / every + 1;
    let bytes = samples as f64 * blocks.len() as f64 * (8 * values) as f64;
    if bytes > MAX_STRIP_BYTES {
        p.push(Problem::new(
            format!("output.strip[{i}].every"),
            format!(
                "the strip would hold {:.1} GiB; record less often",
                bytes / 1024f64.powi(3)
            ),
        ));
    }
    if blocks.len() < MIN_BLOCKS {
        p.push(Problem::new(
            format!("output.strip[{i}].through"),
            format!(
                "the strip has {} blocks; the strip format needs at least {MIN_BLOCKS}",
                blocks.len()
            ),
        ));
    }
    if samples < MIN_TIMES {
        p.push(Problem::new(
            format!("output.strip[{i}].every"),
            format!(
                "the strip would have {samples} sample{}; the strip format needs at least {MIN_TIMES} (record more often or run longer)",
                if samples == 1 { "" } else { "s" }
            ),
        ));
    }
    let (kinds, sampling) = match kinds {
        None => (None, None),
        Some((names, kind_of)) => {
            let of_blocks: Vec<String> = blocks
                .iter()
                .map(|&b| names[usize::from(kind_of(b))].clone())
                .collect();
            let sampling = sampling(
                &of_blocks,
                kind.map(|k| names[usize::from(k)].as_str()),
                names.len(),
            );
            (Some(of_blocks), Some(sampling))
        }
    };
    PlannedStrip {
        name: spec.name.clone(),
        direction: spec.direction,
        blocks,
        every,
        start_step,
        kind,
        kinds,
        sampling,
    }
}

/// What a cell's strip samples, in words (the header's `notes.sampling`): every block of its
/// line, or only those of the one kind `kept` of the cell's `n_kinds`.
fn sampling(of_blocks: &[String], kept: Option<&str>, n_kinds: usize) -> String {
    match kept {
        None => {
            let mut seen: Vec<&str> = Vec::new();
            for k in of_blocks {
                if !seen.contains(&k.as_str()) {
                    seen.push(k);
                }
            }
            format!(
                "every block on the line ({}), evenly spaced along it",
                seen.join(", ")
            )
        }
        Some(k) => format!(
            "only the blocks of kind `{k}` (the kind of the block nearest the strip point): the blocks of the {n_kinds} kinds on the line are not evenly spaced, those of one kind repeat at a lattice period"
        ),
    }
}
