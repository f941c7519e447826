//! The model curves a strip's spectrum is compared with: every branch of a continuum model along
//! the strip's direction at the spectrum's columns, tracked by continuity, and their images.
//!
//! **Images.** A strip cannot tell apart wave numbers that its geometry samples identically, so
//! waves at other wave numbers ξ' of the lattice's zone fold onto column ξ and show as extra
//! ridges. Two things set which:
//!
//! * the lattice along the strip: its dispersion along e repeats every m·2π/d (d the block
//!   spacing), m the smallest integer with m·(e·2r)/d an integer for every contact — along a row
//!   of the running bond (bed joints at ±a1/2) m = 2, up a column m = 1;
//! * the strip's own shape: a strip whose blocks alternate across it with period q blocks (a
//!   vertical strip in the running bond zig-zags by a1 row to row: q = 2; a straight row q = 1)
//!   multiplies the field by a pattern of wave number 2π/(q·d), which shifts waves by multiples
//!   of it (weighted by how much the pattern's phase matters: waves with ξ across the strip).
//!
//! The images are ξ' = n·2π/(q·d) ± ξ in (0, m·π/d], n ≥ 1: along a row of the running bond
//! ξ'a1 = π − ξa1, up a column ξ'a2 = π/2 − ξa2. They are drawn dashed and reported as their own
//! rows, so that a folded ridge is neither counted against nor credited to a primary branch.
//!
//! **Several blocks per cell.** The curves are every band of the cell (all 3·n_blocks branches
//! in 2D) along the strip, from the general Bloch engine; m comes from the contacts'
//! centroid-to-centroid vectors, and q is also the period of the kinds of block along the strip
//! (a Flemish course alternates stretcher and header: q = 2, so each band also shows folded
//! at π/d − ξ, strongly where the two kinds move against each other). Bands with the same label
//! are numbered by ascending ω at the first column: `s`, `p`, `r`, `o`, `r2`, `o2`, ….

use crate::solver::{AnyDispersion, AnyDispersionError};
use continuumnize_formats::strips::Direction;
use continuumnize_runtime::characteristic::Model;
use continuumnize_runtime::label::Label;
use continuumnize_runtime::nalgebra::Vector3;
use continuumnize_runtime::packing::Discrete;
use continuumnize_runtime::velocities::direction;
use std::f64::consts::PI;

/// One branch as seen along the strip.
#[derive(Clone, Debug, PartialEq)]
pub struct CurveBranch {
    /// Its name: the label at the first ξ > 0 (`p`, `s`, `r`), with `′` for an image.
    pub name: String,
    /// 0 for a primary branch; 2n − 1 for the image at n·2π/(q·d) − ξ, 2n for n·2π/(q·d) + ξ.
    pub image: u32,
    /// ω at every column, rad/s (`None` where unstable, ω² < 0).
    pub omega: Vec<Option<f64>>,
    /// |dω/dξ| along the strip at every column, m/s.
    pub slope: Vec<f64>,
    /// The label at every column.
    pub labels: Vec<Label>,
}

/// Every branch of one model along one strip.
#[derive(Clone, Debug, PartialEq)]
pub struct Curves {
    /// The model's name in tables (e.g. `isc`, or `isc k×1.2`).
    pub name: String,
    /// The model.
    pub model: Model,
    /// Column wave numbers, rad/m.
    pub xi: Vec<f64>,
    /// Primary branches first, then images.
    pub branches: Vec<CurveBranch>,
}

/// The fold count m: the lattice's dispersion along `dir` repeats every m·2π/`spacing` (1 … 8;
/// 1 if no such m ≤ 8 exists).
pub fn fold_count(discrete: &Discrete, dir: Direction, spacing: f64) -> u32 {
    let steps: Vec<Vector3<f64>> = discrete.contacts.iter().map(|c| c.r * 2.0).collect();
    fold_count_steps(&steps, dir, spacing)
}

/// [`fold_count`] from the contacts' centroid-to-centroid vectors (m; one block: 2r), for a
/// cell of any number of blocks.
pub fn fold_count_steps(steps: &[Vector3<f64>], dir: Direction, spacing: f64) -> u32 {
    let e = direction(dir.theta());
    'm: for m in 1..=8u32 {
        for d in steps {
            let x = m as f64 * d.dot(&e) / spacing;
            if (x - x.round()).abs() > 1e-6 {
                continue 'm;
            }
        }
        return m;
    }
    1
}

fn tracked(
    solver: &AnyDispersion<'_>,
    model: Model,
    theta: f64,
    xis: &[f64],
    image: u32,
    names: &mut Vec<String>,
) -> Result<Vec<CurveBranch>, AnyDispersionError> {
    let points = solver.sweep(model, continuumnize_runtime::Direction::radians(theta), xis)?;
    let e = direction(theta);
    let nb = points.first().map_or(0, |p| p.branches.len());
    let probe = points
        .iter()
        .position(|p| p.xi != 0.0)
        .unwrap_or(0)
        .min(points.len().saturating_sub(1));
    let mut out = Vec::with_capacity(nb);
    for bi in 0..nb {
        let find = |p: &continuumnize_runtime::dispersion::Point| {
            p.branches
                .iter()
                .find(|b| b.index == bi)
                .cloned()
                .expect("tracked branch")
        };
        let label = points.get(probe).map_or(Label::P, |p| find(p).label);
        let mut name = format!("{}{}", label, if image > 0 { "′" } else { "" });
        if image > 1 {
            name = format!("{label}′{image}");
        }
        if solver.is_cell() {
            // Bands of one label, numbered in ascending ω at the probe.
            let base = (1..)
                .map(|k: usize| {
                    if k == 1 {
                        label.to_string()
                    } else {
                        format!("{label}{k}")
                    }
                })
                .find(|b| {
                    let n = match image {
                        0 => b.clone(),
                        1 => format!("{b}′"),
                        i => format!("{b}′{i}"),
                    };
                    !names.contains(&n)
                })
                .expect("an unused name");
            name = match image {
                0 => base,
                1 => format!("{base}′"),
                i => format!("{base}′{i}"),
            };
        }
        if names.contains(&name) {
            name = format!("{name}#{bi}");
        }
        names.push(name.clone());
        let (mut omega, mut slope, mut labels) = (Vec::new(), Vec::new(), Vec::new());
        for p in &points {
            let b = find(p);
            omega.push(b.omega().filter(|w| w.is_finite()));
            slope.push(
                b.group_velocity
                    .map_or(0.0, |g| (g[0] * e.x + g[1] * e.y + g[2] * e.z).abs()),
            );
            labels.push(b.label);
        }
        out.push(CurveBranch {
            name,
            image,
            omega,
            slope,
            labels,
        });
    }
    Ok(out)
}

/// The period q (in blocks, 1 … 8) with which the strip's blocks repeat their offsets across it:
/// 1 for a straight strip (or without centroids), 2 for a zig-zag (m, the across offsets).
pub fn across_period(across: Option<&[f64]>, spacing: f64) -> u32 {
    let Some(c) = across else { return 1 };
    let tol = 1e-6 * spacing;
    'q: for q in 1..=8usize {
        if c.len() <= q {
            return 1;
        }
        for j in q..c.len() {
            if (c[j] - c[j - q]).abs() > tol {
                continue 'q;
            }
        }
        return q as u32;
    }
    1
}

/// The period q (in blocks, 1 … 8) with which the strip repeats both its blocks' offsets across
/// it and their kinds (`kinds`: one name per block; `None` or one kind: [`across_period`]).
pub fn strip_period(across: Option<&[f64]>, kinds: Option<&[String]>, spacing: f64) -> u32 {
    let q0 = across_period(across, spacing);
    let Some(k) = kinds.filter(|k| k.iter().any(|x| *x != k[0])) else {
        return q0;
    };
    let tol = 1e-6 * spacing;
    'q: for q in 1..=8usize {
        if k.len() <= q {
            return 1;
        }
        for j in q..k.len() {
            let off = across.is_some_and(|c| c.len() == k.len() && (c[j] - c[j - q]).abs() > tol);
            if k[j] != k[j - q] || off {
                continue 'q;
            }
        }
        return q as u32;
    }
    1
}

/// `xi` continued past its end, at its own step, through every wave number of `starts` beyond
/// it (each included exactly).
fn extended_grid(xi: &[f64], starts: &[f64]) -> Vec<f64> {
    let mut ext = xi.to_vec();
    let (Some(&last), true) = (xi.last(), xi.len() > 1) else {
        return ext;
    };
    let step = (last - xi[0]) / (xi.len() - 1) as f64;
    let mut sorted: Vec<f64> = starts.iter().copied().filter(|s| *s > last).collect();
    sorted.sort_by(f64::total_cmp);
    let mut at = last;
    for s in sorted {
        let n = ((s - at) / step).ceil().max(1.0) as usize;
        for k in 1..=n {
            ext.push(at + (s - at) * k as f64 / n as f64);
        }
        at = s;
    }
    ext
}

/// Names a cell's images after the bands they continue: an image starts at ξ' = `start` (its
/// first column, ξ = 0), where the band of the same tracked index in `bands` (the primaries
/// tracked on over `ext`) has its ω; the image takes that band's name (`s′`, `r2′`), and so
/// its colour. An image whose ω matches no band there (to 1e-9) keeps its own name.
fn name_after_primaries(
    images: &mut [CurveBranch],
    primaries: &[CurveBranch],
    bands: &[CurveBranch],
    ext: &[f64],
    start: f64,
    index: u32,
    names: &mut Vec<String>,
) {
    let col = ext
        .iter()
        .position(|x| (x - start).abs() <= 1e-9 * start.abs().max(f64::MIN_POSITIVE));
    let suffix = if index == 1 {
        "′".to_string()
    } else {
        format!("′{index}")
    };
    // The group's own names are given anew (matched or not), so that none is used twice.
    names.retain(|n| !images.iter().any(|i| &i.name == n));
    let mut taken: Vec<usize> = Vec::new();
    for img in images.iter_mut() {
        let w = img.omega.first().copied().flatten();
        let best = match (w, col) {
            (Some(w), Some(col)) => bands
                .iter()
                .enumerate()
                .filter(|(k, _)| !taken.contains(k))
                .filter_map(|(k, b)| {
                    b.omega
                        .get(col)
                        .copied()
                        .flatten()
                        .map(|v| (k, (v - w).abs()))
                })
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .filter(|(_, d)| *d <= 1e-9 * w.abs().max(1.0)),
            _ => None,
        };
        let matched = best
            .and_then(|(k, _)| primaries.get(k).map(|p| (k, format!("{}{suffix}", p.name))))
            .filter(|(_, n)| !names.contains(n));
        img.name = match matched {
            Some((k, n)) => {
                taken.push(k);
                n
            }
            None => {
                // Its own label, numbered past the names in use.
                let label: String = img.name.chars().take_while(|c| c.is_alphabetic()).collect();
                (1..)
                    .map(|k: usize| {
                        if k == 1 {
                            format!("{label}{suffix}")
                        } else {
                            format!("{label}{k}{suffix}")
                        }
                    })
                    .find(|n| !names.contains(n))
                    .expect("an unused name")
            }
        };
        names.push(img.name.clone());
    }
}

/// The branches of `model` along `dir` at the wave numbers `xi` (rad/m), with their images when
/// `images` is set (see the module documentation); `across` is the strip's period q.
#[allow(clippy::too_many_arguments)]
pub fn model_curves(
    solver: &AnyDispersion<'_>,
    model: Model,
    name: &str,
    dir: Direction,
    spacing: f64,
    across: u32,
    xi: &[f64],
    images: bool,
) -> Result<Curves, AnyDispersionError> {
    let theta = dir.theta();
    let mut names = Vec::new();
    let mut branches = tracked(solver, model, theta, xi, 0, &mut names)?;
    if images {
        let m = fold_count_steps(&solver.steps(), dir, spacing);
        let q = across.max(1);
        let g = 2.0 * PI / (q as f64 * spacing);
        let half_period = m as f64 * PI / spacing;
        // A cell's bands tracked on past the grid to every image's start n·g, so that each image
        // can be named after the band it continues.
        let continued = if solver.is_cell() {
            let starts: Vec<f64> = (1..m * q).map(|n| n as f64 * g).collect();
            let ext = extended_grid(xi, &starts);
            let mut scratch = Vec::new();
            Some((tracked(solver, model, theta, &ext, 0, &mut scratch)?, ext))
        } else {
            None
        };
        for n in 1..m * q {
            for sign in [-1.0, 1.0] {
                let xs: Vec<f64> = xi.iter().map(|x| n as f64 * g + sign * x).collect();
                // Keep the image only where it lies in the zone (0, P/2]; elsewhere it repeats
                // another wave number already drawn.
                let inside: Vec<bool> = xs
                    .iter()
                    .map(|x| {
                        *x > 0.0
                            && (*x < half_period * (1.0 - 1e-12)
                                || (sign < 0.0 && *x <= half_period * (1.0 + 1e-12)))
                    })
                    .collect();
                if inside.iter().filter(|b| **b).count() < 2 {
                    continue;
                }
                let index = 2 * n - if sign < 0.0 { 1 } else { 0 };
                let mut more = tracked(solver, model, theta, &xs, index, &mut names)?;
                if let Some((bands, ext)) = &continued {
                    name_after_primaries(
                        &mut more, &branches, bands, ext, xs[0], index, &mut names,
                    );
                }
                for b in &mut more {
                    for (w, ok) in b.omega.iter_mut().zip(&inside) {
                        if !ok {
                            *w = None;
                        }
                    }
                }
                branches.extend(more);
            }
        }
    }
    Ok(Curves {
        name: name.to_string(),
        model,
        xi: xi.to_vec(),
        branches,
    })
}
