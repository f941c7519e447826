//! The six-DOF step kernel: contact forces over each row's segments, fused with the leapfrog
//! form of velocity Verlet, in parallel over rows — the 2D kernel's scheme ([`crate::kernel`])
//! with six fields.
//!
//! # Scheme
//! From u^n and v^{n−½}: v^{n+½} = v^{n−½} + Δt F(u^n)/m (rotations: Δt τ_i/J_ii), then
//! u^{n+1} = u^n + Δt v^{n+½}. u is double-buffered, so rows are independent.
//!
//! # Layout
//! Each row is processed in tiles of up to [`TILE`] blocks: the tile's six force components
//! accumulate in a stack array, one directed contact (segment) at a time, in a branch-free loop
//! over contiguous loads of the block and its neighbour; then the tile is kicked and drifted.
//! No allocation happens in a step. Rows are split over threads by the same fixed binary tree
//! as in 2D (`rayon::join` down to [`GRAIN`] blocks), so every sum comes out in the same order
//! on any number of threads. Each leaf runs with flush-to-zero ([`crate::subnormal`]).
//!
//! # Active region
//! Each row updates only its active local range (`StepIn3::active`): the blocks a disturbance
//! can have reached, as in 2D ([`crate::active`]); the others stay exactly at rest.
//!
//! # Measuring steps
//! With `MEASURE` the kernel also sums what the energy and momentum rows need: ½ v⁻·M v⁺,
//! ½ v̄·M v̄, −½ u·F, Σ m v̄ and the angular momentum Σ m x × v̄ + J ω̄ about the origin.
//!
//! # Dampers
//! With `DAMP` each rotation has its damper −C̄_ii θ̇_i, integrated implicitly (midpoint) in the
//! kick as in 2D: ω⁺ = [(1 − β) ω⁻ + Δt τ/J] / (1 + β), β = C̄_ii Δt / (2 J_ii); its power
//! Σ C̄ ω̄² is summed every step for the energy balance.

use super::fields::{DOFS, Dofs6, View6, ViewMut6};
use super::lattice::{Lattice3, Row3};
use super::split::{Kernel3, Pair};
use crate::lattice::Target;
use crate::subnormal::FlushToZero;

/// Blocks per tile (the six force components of a tile, 12 kB, stay in L1).
pub const TILE: usize = 256;

/// Rows are split for threads until a piece has at most this many blocks.
pub const GRAIN: usize = 6144;

/// The constants of one kind of block.
#[derive(Clone, Debug, PartialEq)]
pub struct KindCoef3 {
    /// Δt divided by the mass or moment of inertia of each DOF, s/kg or s/(kg·m²).
    pub dt_m: [f64; DOFS],
    /// Mass and moments of inertia J11, J22, J33, kg and kg·m².
    pub masses: [f64; DOFS],
    /// The rotational dampers C̄11, C̄22, C̄33, N·m·s (zero: none).
    pub damping: [f64; 3],
    /// Rotation i with its damper: ω⁺ = c1 ω⁻ + c2 τ, c1 = (1 − β)/(1 + β), β = C̄_ii Δt/(2J_ii).
    pub c1: [f64; 3],
    /// c2 = Δt / (J_ii (1 + β)), s/(kg·m²).
    pub c2: [f64; 3],
}

/// Constants of a step.
#[derive(Clone, Debug, PartialEq)]
pub struct StepCoef3 {
    /// Time step Δt, s.
    pub dt: f64,
    /// Per kind of block (indexed by [`Row3::kind`]; one for a one-block packing).
    pub kinds: Vec<KindCoef3>,
    /// Treat subnormal numbers as zero in the kernel (on by default).
    pub flush_subnormals: bool,
}

impl StepCoef3 {
    /// The constants for a lattice and a time step (s), without dampers.
    pub fn new(lat: &Lattice3, dt: f64) -> Self {
        Self::damped(lat, dt, [0.0; 3])
    }

    /// The constants with rotational dampers C̄_ii (N·m·s) about the three axes for the first
    /// kind of block, integrated implicitly (midpoint) in the kick as in 2D ([`crate::effects`]);
    /// every other kind's are in proportion to its J_ii (C̄_ii = 2ζ J_ii ω_i).
    pub fn damped(lat: &Lattice3, dt: f64, damping: [f64; 3]) -> Self {
        let first = lat.block_masses();
        let kinds = lat
            .kinds
            .iter()
            .map(|k| {
                let masses = k.dof_masses();
                let damping: [f64; 3] =
                    std::array::from_fn(|i| damping[i] * masses[3 + i] / first[3 + i]);
                let beta: [f64; 3] =
                    std::array::from_fn(|i| damping[i] * dt / (2.0 * masses[3 + i]));
                KindCoef3 {
                    dt_m: masses.map(|m| dt / m),
                    masses,
                    damping,
                    c1: beta.map(|b| (1.0 - b) / (1.0 + b)),
                    c2: std::array::from_fn(|i| dt / (masses[3 + i] * (1.0 + beta[i]))),
                }
            })
            .collect();
        StepCoef3 {
            dt,
            kinds,
            flush_subnormals: true,
        }
    }

    /// The constants of block `n`'s kind.
    pub fn of_block(&self, lat: &Lattice3, n: usize) -> &KindCoef3 {
        &self.kinds[usize::from(lat.row_of_block(n).kind)]
    }

    /// Whether any damper is on.
    pub fn is_damped(&self) -> bool {
        self.kinds.iter().flat_map(|k| k.damping).any(|c| c != 0.0)
    }
}

/// Sums over the blocks of one step (raw: the caller scales them).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sums3 {
    /// Σ m v⁻·v⁺ + J ω⁻·ω⁺ (twice the modified kinetic energy), J.
    pub vv: f64,
    /// Σ m v̄² + J ω̄² with v̄ = (v⁻ + v⁺)/2 (twice the kinetic energy at t_n), J.
    pub vbar2: f64,
    /// Σ u·F(u) over the lattice forces (−2 × the potential energy), J.
    pub uf: f64,
    /// Linear momentum Σ m v̄, N·s.
    pub p: [f64; 3],
    /// Angular momentum about the origin Σ m x × v̄ + J ω̄, kg·m²/s.
    pub l: [f64; 3],
    /// Σ F_load·u over the held load, J.
    pub load_u: f64,
    /// Σ C̄ ω̄² (the dampers' power at t_n; every step with dampers), W.
    pub diss: f64,
    /// Σ C̄ ω̄ ω⁺ (the half step of the dampers' work not yet in the trapezoid), W.
    pub pending: f64,
    /// Number of blocks updated.
    pub updated: usize,
}

impl std::ops::Add for Sums3 {
    type Output = Sums3;
    fn add(self, o: Sums3) -> Sums3 {
        Sums3 {
            vv: self.vv + o.vv,
            vbar2: self.vbar2 + o.vbar2,
            uf: self.uf + o.uf,
            p: std::array::from_fn(|k| self.p[k] + o.p[k]),
            l: std::array::from_fn(|k| self.l[k] + o.l[k]),
            load_u: self.load_u + o.load_u,
            diss: self.diss + o.diss,
            pending: self.pending + o.pending,
            updated: self.updated + o.updated,
        }
    }
}

/// The force accumulators of one tile.
struct Tile {
    f: [[f64; TILE]; DOFS],
}

impl Tile {
    fn new() -> Self {
        Tile {
            f: [[0.0; TILE]; DOFS],
        }
    }
}

/// The lattice forces on local blocks `a..b` of `row` into the first `b − a` entries of `tile`.
#[inline(always)]
fn tile_forces(lat: &Lattice3, row: &Row3, a: usize, b: usize, u: &View6<'_>, tile: &mut Tile) {
    let m = b - a;
    for f in &mut tile.f {
        f[..m].fill(0.0);
    }
    for seg in lat.row_segments(row) {
        let lo = (seg.lo as usize).max(a);
        let hi = (seg.hi as usize).min(b);
        if lo >= hi {
            continue;
        }
        let n = hi - lo;
        let s = row.start + lo;
        let o = lo - a;
        let me: [&[f64]; DOFS] = std::array::from_fn(|c| &u.c[c][s..s + n]);
        let nb = match seg.target {
            Target::Block(d) => {
                let t = (s as isize + d) as usize;
                Some(std::array::from_fn(|c| &u.c[c][t..t + n]))
            }
            Target::Ground => None,
        };
        match &lat.contacts[seg.contact as usize].kernel {
            Kernel3::Split(law) => contact_run(law, me, nb, &mut tile.f, o),
            Kernel3::Full(law) => contact_run(law, me, nb, &mut tile.f, o),
            Kernel3::Lever(law) => contact_run(law, me, nb, &mut tile.f, o),
        }
    }
}

// `k` indexes the six component slices of a block at once, which no single iterator does.
#[allow(clippy::needless_range_loop)]
/// Adds the forces of one directed contact over a run of blocks `me` with neighbours `nb`
/// (`None`: a fixed face) into the tile from local index `o`.
#[inline(always)]
fn contact_run<L: Pair>(
    law: &L,
    me: [&[f64]; DOFS],
    nb: Option<[&[f64]; DOFS]>,
    f: &mut [[f64; TILE]; DOFS],
    o: usize,
) {
    let n = me[0].len();
    match nb {
        Some(nb) => {
            for k in 0..n {
                let x: [f64; DOFS] = std::array::from_fn(|c| me[c][k]);
                let y: [f64; DOFS] = std::array::from_fn(|c| nb[c][k]);
                for (acc, fc) in f.iter_mut().zip(law.pair(&x, &y)) {
                    acc[o + k] += fc;
                }
            }
        }
        None => {
            for k in 0..n {
                let x: [f64; DOFS] = std::array::from_fn(|c| me[c][k]);
                for (acc, fc) in f.iter_mut().zip(law.ground(&x)) {
                    acc[o + k] += fc;
                }
            }
        }
    }
}

/// What a step reads.
pub struct StepIn3<'a> {
    /// The lattice.
    pub lat: &'a Lattice3,
    /// Step constants.
    pub coef: &'a StepCoef3,
    /// u^n.
    pub u: View6<'a>,
    /// The active local range of every row (the blocks updated; the rest stay at rest).
    pub active: &'a [(u32, u32)],
    /// A held external force and torque per block (N, N·m), added to the lattice forces.
    pub load: Option<View6<'a>>,
}

/// What a step writes, over flat indices `base..`.
struct StepOut<'a> {
    base: usize,
    un: ViewMut6<'a>,
    v: ViewMut6<'a>,
}

impl<'a> StepOut<'a> {
    fn split(self, flat: usize) -> (StepOut<'a>, StepOut<'a>) {
        let at = flat - self.base;
        let (ua, ub) = self.un.split_at(at);
        let (va, vb) = self.v.split_at(at);
        (
            StepOut {
                base: self.base,
                un: ua,
                v: va,
            },
            StepOut {
                base: flat,
                un: ub,
                v: vb,
            },
        )
    }
}

#[inline(always)]
fn leaf_body<const MEASURE: bool, const DAMP: bool>(
    inp: &StepIn3<'_>,
    rows: &[Row3],
    active: &[(u32, u32)],
    out: &mut StepOut<'_>,
) -> Sums3 {
    let mut tile = Tile::new();
    let coef = inp.coef;
    let dt = coef.dt;
    let mut sums = Sums3::default();
    for (row, &(alo, ahi)) in rows.iter().zip(active) {
        let kc = &coef.kinds[usize::from(row.kind)];
        let (dt_m, mass) = (kc.dt_m, kc.masses);
        let (mut a, end) = (alo as usize, ahi as usize);
        sums.updated += end.saturating_sub(a);
        while a < end {
            let b = (a + TILE).min(end);
            tile_forces(inp.lat, row, a, b, &inp.u, &mut tile);
            let n = b - a;
            let g = row.start + a;
            let l = g - out.base;
            if MEASURE {
                for c in 0..DOFS {
                    let u = &inp.u.c[c][g..g + n];
                    sums.uf += u
                        .iter()
                        .zip(&tile.f[c][..n])
                        .map(|(x, y)| x * y)
                        .sum::<f64>();
                    if let Some(ld) = &inp.load {
                        let lc = &ld.c[c][g..g + n];
                        sums.load_u += u.iter().zip(lc).map(|(x, y)| x * y).sum::<f64>();
                    }
                }
            }
            if let Some(ld) = &inp.load {
                for c in 0..DOFS {
                    let lc = &ld.c[c][g..g + n];
                    for (fk, lk) in tile.f[c][..n].iter_mut().zip(lc) {
                        *fk += lk;
                    }
                }
            }
            for c in 0..DOFS {
                // With MEASURE the tile's force is replaced by v̄ once used (for the momenta).
                let (u, f) = (&inp.u.c[c][g..g + n], &mut tile.f[c][..n]);
                let un = &mut out.un.c[c][l..l + n];
                let v = &mut out.v.c[c][l..l + n];
                if DAMP && c >= 3 {
                    let (c1, c2, cd) = (kc.c1[c - 3], kc.c2[c - 3], kc.damping[c - 3]);
                    for k in 0..n {
                        let (o, w) = (v[k], c1 * v[k] + c2 * f[k]);
                        let bar = 0.5 * (o + w);
                        sums.diss += cd * bar * bar;
                        if MEASURE {
                            sums.vv += mass[c] * o * w;
                            sums.vbar2 += mass[c] * bar * bar;
                            sums.pending += cd * bar * w;
                            f[k] = bar;
                        }
                        v[k] = w;
                        un[k] = u[k] + dt * w;
                    }
                } else if MEASURE {
                    for k in 0..n {
                        let (o, w) = (v[k], v[k] + dt_m[c] * f[k]);
                        let bar = 0.5 * (o + w);
                        sums.vv += mass[c] * o * w;
                        sums.vbar2 += mass[c] * bar * bar;
                        f[k] = bar;
                        v[k] = w;
                        un[k] = u[k] + dt * w;
                    }
                } else {
                    for k in 0..n {
                        v[k] += dt_m[c] * f[k];
                        un[k] = u[k] + dt * v[k];
                    }
                }
            }
            if MEASURE {
                // Momenta from v̄, the mean of the half steps.
                let (xs, ys, zs) = (
                    &inp.lat.x[g..g + n],
                    &inp.lat.y[g..g + n],
                    &inp.lat.z[g..g + n],
                );
                for k in 0..n {
                    let bar: [f64; DOFS] = std::array::from_fn(|c| tile.f[c][k]);
                    let m = mass[0];
                    for (pc, bc) in sums.p.iter_mut().zip(&bar[..3]) {
                        *pc += m * bc;
                    }
                    let (x, y, z) = (xs[k], ys[k], zs[k]);
                    sums.l[0] += m * (y * bar[2] - z * bar[1]) + mass[3] * bar[3];
                    sums.l[1] += m * (z * bar[0] - x * bar[2]) + mass[4] * bar[4];
                    sums.l[2] += m * (x * bar[1] - y * bar[0]) + mass[5] * bar[5];
                }
            }
            a = b;
        }
    }
    sums
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn leaf_avx2<const MEASURE: bool, const DAMP: bool>(
    inp: &StepIn3<'_>,
    rows: &[Row3],
    active: &[(u32, u32)],
    out: &mut StepOut<'_>,
) -> Sums3 {
    leaf_body::<MEASURE, DAMP>(inp, rows, active, out)
}

fn leaf<const MEASURE: bool, const DAMP: bool>(
    inp: &StepIn3<'_>,
    rows: &[Row3],
    active: &[(u32, u32)],
    out: &mut StepOut<'_>,
) -> Sums3 {
    let _flush = FlushToZero::new(inp.coef.flush_subnormals);
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2 (checked just above).
        return unsafe { leaf_avx2::<MEASURE, DAMP>(inp, rows, active, out) };
    }
    leaf_body::<MEASURE, DAMP>(inp, rows, active, out)
}

fn split_rows<const MEASURE: bool, const DAMP: bool>(
    inp: &StepIn3<'_>,
    rows: &[Row3],
    active: &[(u32, u32)],
    mut out: StepOut<'_>,
) -> Sums3 {
    let blocks: usize = rows.iter().map(|r| r.len).sum();
    if rows.len() < 2 || blocks <= GRAIN {
        return leaf::<MEASURE, DAMP>(inp, rows, active, &mut out);
    }
    let mid = rows.len() / 2;
    let (oa, ob) = out.split(rows[mid].start);
    let (ra, rb) = rows.split_at(mid);
    let (aa, ab) = active.split_at(mid);
    let (sa, sb) = rayon::join(
        || split_rows::<MEASURE, DAMP>(inp, ra, aa, oa),
        || split_rows::<MEASURE, DAMP>(inp, rb, ab, ob),
    );
    sa + sb
}

/// One step: reads u^n and v^{n−½}, writes v^{n+½} (in place) and u^{n+1}; `DAMP` with the
/// rotational dampers of the step constants.
pub fn step<const MEASURE: bool, const DAMP: bool>(
    inp: &StepIn3<'_>,
    un: &mut Dofs6,
    v: &mut Dofs6,
) -> Sums3 {
    let out = StepOut {
        base: 0,
        un: un.view_mut(),
        v: v.view_mut(),
    };
    debug_assert_eq!(inp.active.len(), inp.lat.rows.len());
    split_rows::<MEASURE, DAMP>(inp, &inp.lat.rows, inp.active, out)
}

fn forces_split(lat: &Lattice3, u: &View6<'_>, rows: &[Row3], base: usize, f: ViewMut6<'_>) {
    let blocks: usize = rows.iter().map(|r| r.len).sum();
    if rows.len() < 2 || blocks <= GRAIN {
        let mut tile = Tile::new();
        for row in rows {
            let mut a = 0;
            while a < row.len {
                let b = (a + TILE).min(row.len);
                tile_forces(lat, row, a, b, u, &mut tile);
                let l = row.start + a - base;
                for c in 0..DOFS {
                    f.c[c][l..l + b - a].copy_from_slice(&tile.f[c][..b - a]);
                }
                a = b;
            }
        }
        return;
    }
    let mid = rows.len() / 2;
    let (fa, fb) = f.split_at(rows[mid].start - base);
    let (ra, rb) = rows.split_at(mid);
    rayon::join(
        || forces_split(lat, u, ra, base, fa),
        || forces_split(lat, u, rb, rows[mid].start, fb),
    );
}

/// The lattice forces F(u) on every block (N ×3, N·m ×3) into `f`.
pub fn forces(lat: &Lattice3, u: &Dofs6, f: &mut Dofs6) {
    forces_split(lat, &u.view(), &lat.rows, 0, f.view_mut());
}

/// The lattice force and torque on one block (N ×3, N·m ×3).
pub fn block_force(lat: &Lattice3, u: &Dofs6, n: usize) -> [f64; DOFS] {
    let row = lat.row_of_block(n);
    let k = n - row.start;
    let mut tile = Tile::new();
    tile_forces(lat, row, k, k + 1, &u.view(), &mut tile);
    std::array::from_fn(|c| tile.f[c][0])
}

/// The potential energy U(u), J, summed contact by contact (each contact once: γ+ only, and
/// the fixed faces) — the reference the kernel's −½ u·F is tested against.
pub fn potential_energy(lat: &Lattice3, u: &Dofs6) -> f64 {
    let mut e = 0.0;
    for row in &lat.rows {
        for seg in lat.row_segments(row) {
            let dc = &lat.contacts[seg.contact as usize];
            for k in seg.lo as usize..seg.hi as usize {
                let n = row.start + k;
                let me = u.block(n);
                e += match seg.target {
                    Target::Block(d) if dc.sign > 0 => {
                        dc.law.energy(&me, &u.block((n as isize + d) as usize))
                    }
                    Target::Block(_) => continue,
                    Target::Ground => dc.law.energy(&me, &[0.0; DOFS]),
                };
            }
        }
    }
    e
}
