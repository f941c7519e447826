//! The step kernel: contact forces over each row's segments, fused with the leapfrog form of
//! velocity Verlet, in parallel over rows.
//!
//! # Scheme
//! With half-step velocities v^{n−½} and displacements u^n, one call computes the lattice force
//! F(u^n) and
//!
//! ```text
//! v^{n+½} = v^{n−½} + Δt (F(u^n) + F_load) / m          (rotation: implicit damper, see effects)
//! u^{n+1} = u^n + Δt v^{n+½}
//! ```
//!
//! which is velocity Verlet with the second half-kick of step n merged into the first of step
//! n + 1. u is double-buffered (read `u^n`, write `u^{n+1}`), so rows are independent.
//!
//! # Layout
//! Each row is processed in tiles of up to [`TILE`] blocks: the tile's forces accumulate in a
//! stack array, one directed contact (segment) at a time, in a branch-free loop whose loads of
//! the block and of its neighbour are both contiguous; then the tile is kicked and drifted. No
//! allocation happens in a step. Work is split over rows by a fixed binary tree (`rayon::join`),
//! so every sum comes out in the same order on any number of threads: runs are reproducible.
//!
//! # Several kinds of block
//! A row holds blocks of one kind, so the masses are per row ([`KindCoef`]); the contact law is
//! per segment, so the inner loops are monomorphised for the one-block law and the lever-arm
//! law ([`crate::stiffness::Law`]) and the match happens once per run of blocks.
//!
//! # Subnormals
//! Each leaf runs with flush-to-zero ([`crate::subnormal`]): the precursor ahead of a wave front
//! passes through the subnormal range, where every operation would cost tens of cycles more.
//!
//! # Measuring steps
//! With `MEASURE` the kernel also sums, over the updated blocks, the products needed for the
//! energy (½ v⁻·M v⁺, ½ v̄·M v̄, −½ u·F), momentum and the dampers' work; a measuring step costs
//! about one more pass, and only happens at the energy cadence.

use super::effects::KernelFx;
use super::fields::{Dofs, DofsMut, DofsRef};
use super::lattice::{Lattice, Row, Target};
use super::stiffness::{Coeffs2, Law, Lever2};
use super::subnormal::FlushToZero;

/// Blocks per tile (the forces of a tile stay in L1).
pub const TILE: usize = 256;

/// Rows are split for threads until a piece has at most this many blocks.
const GRAIN: usize = 6144;

/// The constants of one kind of block.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KindCoef {
    /// Δt / m, s/kg.
    pub dt_m: f64,
    /// Rotation: ω⁺ = c1 ω⁻ + c2 τ; c1 = (1 − β)/(1 + β) (1 without dampers).
    pub c1: f64,
    /// c2 = Δt / (I (1 + β)), s/(kg·m²).
    pub c2: f64,
    /// Block mass, kg.
    pub mass: f64,
    /// Block inertia I33, kg·m².
    pub inertia: f64,
    /// This kind's damper C̄33 over the first kind's ([`StepCoef::damping`]): I33 / I33 of kind
    /// 0 (1 for one block), as every damper is 2ζ I33 ω_spin.
    pub damping_weight: f64,
}

/// Constants of a step.
#[derive(Clone, Debug, PartialEq)]
pub struct StepCoef {
    /// Time step Δt, s.
    pub dt: f64,
    /// C̄33 of the first kind's damper, N·m·s (0 without dampers); kind k's is this times its
    /// `damping_weight`.
    pub damping: f64,
    /// Per kind of block (indexed by [`Row::kind`]).
    pub kinds: Vec<KindCoef>,
    /// Treat subnormal numbers as zero in the kernel ([`crate::subnormal`]; on by default).
    pub flush_subnormals: bool,
}

impl StepCoef {
    /// The constants for a lattice, a time step and the damper C̄33 of the first kind of block
    /// (N·m·s, 0 for none); every other kind's is in proportion to its inertia (C̄33 = 2ζ I33 ω).
    pub fn new(lat: &Lattice, dt: f64, damping: f64) -> Self {
        let first = lat.kinds.first().map_or(1.0, |k| k.inertia);
        let kinds = lat
            .kinds
            .iter()
            .enumerate()
            .map(|(i, k)| {
                // Kind 0's weight is exactly 1, so one block is computed as before, bit for bit.
                let weight = if i == 0 { 1.0 } else { k.inertia / first };
                let beta = damping * weight * dt / (2.0 * k.inertia);
                KindCoef {
                    dt_m: dt / k.mass,
                    c1: (1.0 - beta) / (1.0 + beta),
                    c2: dt / (k.inertia * (1.0 + beta)),
                    mass: k.mass,
                    inertia: k.inertia,
                    damping_weight: weight,
                }
            })
            .collect();
        StepCoef {
            dt,
            damping,
            kinds,
            flush_subnormals: true,
        }
    }

    /// The constants of block `n`'s kind.
    pub fn of_block(&self, lat: &Lattice, n: usize) -> &KindCoef {
        &self.kinds[usize::from(lat.row_of_block(n).kind)]
    }
}

/// Sums over the blocks of one step (raw: the caller scales them).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sums {
    /// Σ m v⁻·v⁺ + I ω⁻ω⁺ (twice the modified kinetic energy), J.
    pub vv: f64,
    /// Σ m v̄² + I ω̄² with v̄ = (v⁻ + v⁺)/2 (twice the kinetic energy at t_n), J.
    pub vbar2: f64,
    /// Σ u·F(u) over the lattice forces (−2 × the potential energy), J.
    pub uf: f64,
    /// Σ m v̄1, N·s.
    pub p1: f64,
    /// Σ m v̄2, N·s.
    pub p2: f64,
    /// Σ m (x v̄2 − y v̄1) + I ω̄, about the origin, kg·m²/s.
    pub lz: f64,
    /// Σ F_load·u, J.
    pub load_u: f64,
    /// Σ C̄ ω̄ ω⁺ (the half-step of the damper's work not yet in the trapezoid), W.
    pub pending: f64,
    /// Σ C̄ ω̄² (the damper's power at t_n), W.
    pub diss: f64,
    /// Number of blocks updated.
    pub updated: usize,
}

impl std::ops::Add for Sums {
    type Output = Sums;
    fn add(self, o: Sums) -> Sums {
        Sums {
            vv: self.vv + o.vv,
            vbar2: self.vbar2 + o.vbar2,
            uf: self.uf + o.uf,
            p1: self.p1 + o.p1,
            p2: self.p2 + o.p2,
            lz: self.lz + o.lz,
            load_u: self.load_u + o.load_u,
            pending: self.pending + o.pending,
            diss: self.diss + o.diss,
            updated: self.updated + o.updated,
        }
    }
}

/// The force accumulators of one tile.
struct Tile {
    f1: [f64; TILE],
    f2: [f64; TILE],
    ft: [f64; TILE],
}

impl Tile {
    fn new() -> Self {
        Tile {
            f1: [0.0; TILE],
            f2: [0.0; TILE],
            ft: [0.0; TILE],
        }
    }
}

/// A force law the inner loops are compiled for.
trait RunLaw {
    fn force(&self, me: [f64; 3], nb: [f64; 3]) -> (f64, f64, f64);
    fn ground(&self, me: [f64; 3]) -> (f64, f64, f64);
}

impl RunLaw for Coeffs2 {
    #[inline(always)]
    fn force(&self, me: [f64; 3], nb: [f64; 3]) -> (f64, f64, f64) {
        Coeffs2::force(
            self,
            nb[0] - me[0],
            nb[1] - me[1],
            nb[2] + me[2],
            nb[2] - me[2],
        )
    }
    #[inline(always)]
    fn ground(&self, me: [f64; 3]) -> (f64, f64, f64) {
        Coeffs2::force(self, -me[0], -me[1], me[2], -me[2])
    }
}

impl RunLaw for Lever2 {
    #[inline(always)]
    fn force(&self, me: [f64; 3], nb: [f64; 3]) -> (f64, f64, f64) {
        Lever2::force(self, me, nb)
    }
    #[inline(always)]
    fn ground(&self, me: [f64; 3]) -> (f64, f64, f64) {
        Lever2::ground(self, me)
    }
}

/// Adds the forces of one directed contact over a run of blocks with neighbours `nb`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn contact_run<L: RunLaw>(
    c: &L,
    me: [&[f64]; 3],
    nb: [&[f64]; 3],
    f1: &mut [f64],
    f2: &mut [f64],
    ft: &mut [f64],
) {
    let n = f1.len();
    let (a1, a2, at) = (&me[0][..n], &me[1][..n], &me[2][..n]);
    let (b1, b2, bt) = (&nb[0][..n], &nb[1][..n], &nb[2][..n]);
    let (f2, ft) = (&mut f2[..n], &mut ft[..n]);
    for k in 0..n {
        let (x, y, z) = c.force([a1[k], a2[k], at[k]], [b1[k], b2[k], bt[k]]);
        f1[k] += x;
        f2[k] += y;
        ft[k] += z;
    }
}

/// Adds the forces of one directed contact to fixed ground over a run of blocks.
#[inline(always)]
fn ground_run<L: RunLaw>(c: &L, me: [&[f64]; 3], f1: &mut [f64], f2: &mut [f64], ft: &mut [f64]) {
    let n = f1.len();
    let (a1, a2, at) = (&me[0][..n], &me[1][..n], &me[2][..n]);
    let (f2, ft) = (&mut f2[..n], &mut ft[..n]);
    for k in 0..n {
        let (x, y, z) = c.ground([a1[k], a2[k], at[k]]);
        f1[k] += x;
        f2[k] += y;
        ft[k] += z;
    }
}

/// The lattice forces on local blocks `a..b` of `row` into the first `b − a` entries of `tile`.
#[inline(always)]
fn tile_forces(lat: &Lattice, row: &Row, a: usize, b: usize, u: &DofsRef<'_>, tile: &mut Tile) {
    let m = b - a;
    tile.f1[..m].fill(0.0);
    tile.f2[..m].fill(0.0);
    tile.ft[..m].fill(0.0);
    for seg in lat.row_segments(row) {
        let lo = (seg.lo as usize).max(a);
        let hi = (seg.hi as usize).min(b);
        if lo >= hi {
            continue;
        }
        let c = &lat.contacts[seg.contact as usize].coeffs;
        let n = hi - lo;
        let s = row.start + lo;
        let o = lo - a;
        let me = [&u.u1[s..s + n], &u.u2[s..s + n], &u.th[s..s + n]];
        let (f1, f2, ft) = (
            &mut tile.f1[o..o + n],
            &mut tile.f2[o..o + n],
            &mut tile.ft[o..o + n],
        );
        match (seg.target, c) {
            (Target::Block(d), law) => {
                let t = (s as isize + d) as usize;
                let nb = [&u.u1[t..t + n], &u.u2[t..t + n], &u.th[t..t + n]];
                match law {
                    Law::Sym(c) => contact_run(c, me, nb, f1, f2, ft),
                    Law::Lever(c) => contact_run(c, me, nb, f1, f2, ft),
                }
            }
            (Target::Ground, Law::Sym(c)) => ground_run(c, me, f1, f2, ft),
            (Target::Ground, Law::Lever(c)) => ground_run(c, me, f1, f2, ft),
        }
    }
}

/// What a step reads.
pub struct StepIn<'a> {
    /// The lattice.
    pub lat: &'a Lattice,
    /// Step constants.
    pub coef: &'a StepCoef,
    /// u^n.
    pub u: DofsRef<'a>,
    /// The held load per block, N and N·m (used only with `LOAD`).
    pub load: Option<DofsRef<'a>>,
    /// Active local range of every row.
    pub active: &'a [(u32, u32)],
}

/// What a step writes, over flat indices `base..`.
struct StepOut<'a> {
    base: usize,
    un: DofsMut<'a>,
    v: DofsMut<'a>,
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
fn leaf_body<K: KernelFx, const MEASURE: bool>(
    inp: &StepIn<'_>,
    rows: &[Row],
    active: &[(u32, u32)],
    out: &mut StepOut<'_>,
) -> Sums {
    let mut tile = Tile::new();
    let coef = inp.coef;
    let mut sums = Sums::default();
    let (mut vv, mut vb2, mut uf, mut p1, mut p2, mut lz, mut lu, mut pend, mut diss) =
        (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for (row, &(alo, ahi)) in rows.iter().zip(active) {
        let c = coef.kinds[usize::from(row.kind)];
        let dt = coef.dt;
        let mut a = alo as usize;
        let end = ahi as usize;
        sums.updated += end.saturating_sub(a);
        while a < end {
            let b = (a + TILE).min(end);
            tile_forces(inp.lat, row, a, b, &inp.u, &mut tile);
            let n = b - a;
            let g = row.start + a;
            let l = g - out.base;
            let (u1, u2, ut) = (
                &inp.u.u1[g..g + n],
                &inp.u.u2[g..g + n],
                &inp.u.th[g..g + n],
            );
            let (n1, n2, nt) = (
                &mut out.un.u1[l..l + n],
                &mut out.un.u2[l..l + n],
                &mut out.un.th[l..l + n],
            );
            let (v1, v2, vt) = (
                &mut out.v.u1[l..l + n],
                &mut out.v.u2[l..l + n],
                &mut out.v.th[l..l + n],
            );
            let (f1, f2, ft) = (&tile.f1[..n], &tile.f2[..n], &tile.ft[..n]);
            let (l1, l2, lt) = match (K::LOAD, inp.load) {
                (true, Some(ld)) => (&ld.u1[g..g + n], &ld.u2[g..g + n], &ld.th[g..g + n]),
                _ => (&f1[..0], &f2[..0], &ft[..0]),
            };
            if !MEASURE && !K::DISS {
                // The hot path: kick and drift.
                for k in 0..n {
                    let (x, y, z) = if K::LOAD {
                        (f1[k] + l1[k], f2[k] + l2[k], ft[k] + lt[k])
                    } else {
                        (f1[k], f2[k], ft[k])
                    };
                    v1[k] += c.dt_m * x;
                    v2[k] += c.dt_m * y;
                    vt[k] = if K::DAMP {
                        c.c1 * vt[k] + c.c2 * z
                    } else {
                        vt[k] + c.c2 * z
                    };
                    n1[k] = u1[k] + dt * v1[k];
                    n2[k] = u2[k] + dt * v2[k];
                    nt[k] = ut[k] + dt * vt[k];
                }
            } else {
                let (xs, ys) = (&inp.lat.x[g..g + n], &inp.lat.y[g..g + n]);
                for k in 0..n {
                    let (x, y, z) = if K::LOAD {
                        (f1[k] + l1[k], f2[k] + l2[k], ft[k] + lt[k])
                    } else {
                        (f1[k], f2[k], ft[k])
                    };
                    let (o1, o2, ot) = (v1[k], v2[k], vt[k]);
                    let w1 = o1 + c.dt_m * x;
                    let w2 = o2 + c.dt_m * y;
                    let wt = if K::DAMP {
                        c.c1 * ot + c.c2 * z
                    } else {
                        ot + c.c2 * z
                    };
                    v1[k] = w1;
                    v2[k] = w2;
                    vt[k] = wt;
                    n1[k] = u1[k] + dt * w1;
                    n2[k] = u2[k] + dt * w2;
                    nt[k] = ut[k] + dt * wt;
                    let bt = 0.5 * (ot + wt);
                    if K::DISS {
                        diss += c.damping_weight * bt * bt;
                    }
                    if MEASURE {
                        let (b1, b2) = (0.5 * (o1 + w1), 0.5 * (o2 + w2));
                        vv += c.mass * (o1 * w1 + o2 * w2) + c.inertia * ot * wt;
                        vb2 += c.mass * (b1 * b1 + b2 * b2) + c.inertia * bt * bt;
                        uf += u1[k] * f1[k] + u2[k] * f2[k] + ut[k] * ft[k];
                        p1 += c.mass * b1;
                        p2 += c.mass * b2;
                        lz += c.mass * (xs[k] * b2 - ys[k] * b1) + c.inertia * bt;
                        if K::LOAD {
                            lu += l1[k] * u1[k] + l2[k] * u2[k] + lt[k] * ut[k];
                        }
                        if K::DAMP {
                            pend += c.damping_weight * bt * wt;
                        }
                    }
                }
            }
            a = b;
        }
    }
    sums.vv = vv;
    sums.vbar2 = vb2;
    sums.uf = uf;
    sums.p1 = p1;
    sums.p2 = p2;
    sums.lz = lz;
    sums.load_u = lu;
    sums.pending = coef.damping * pend;
    sums.diss = coef.damping * diss;
    sums
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn leaf_avx2<K: KernelFx, const MEASURE: bool>(
    inp: &StepIn<'_>,
    rows: &[Row],
    active: &[(u32, u32)],
    out: &mut StepOut<'_>,
) -> Sums {
    leaf_body::<K, MEASURE>(inp, rows, active, out)
}

fn leaf<K: KernelFx, const MEASURE: bool>(
    inp: &StepIn<'_>,
    rows: &[Row],
    active: &[(u32, u32)],
    out: &mut StepOut<'_>,
) -> Sums {
    let _flush = FlushToZero::new(inp.coef.flush_subnormals);
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2 (checked just above).
        return unsafe { leaf_avx2::<K, MEASURE>(inp, rows, active, out) };
    }
    leaf_body::<K, MEASURE>(inp, rows, active, out)
}

fn split_rows<K: KernelFx, const MEASURE: bool>(
    inp: &StepIn<'_>,
    rows: &[Row],
    active: &[(u32, u32)],
    mut out: StepOut<'_>,
) -> Sums {
    let blocks: usize = rows.iter().map(|r| r.len).sum();
    if rows.len() < 2 || blocks <= GRAIN {
        return leaf::<K, MEASURE>(inp, rows, active, &mut out);
    }
    let mid = rows.len() / 2;
    let (oa, ob) = out.split(rows[mid].start);
    let (ra, rb) = rows.split_at(mid);
    let (aa, ab) = active.split_at(mid);
    let (sa, sb) = rayon::join(
        || split_rows::<K, MEASURE>(inp, ra, aa, oa),
        || split_rows::<K, MEASURE>(inp, rb, ab, ob),
    );
    sa + sb
}

/// One step: reads u^n and v^{n−½}, writes v^{n+½} (in place) and u^{n+1}.
pub fn step<K: KernelFx, const MEASURE: bool>(
    inp: &StepIn<'_>,
    un: &mut Dofs,
    v: &mut Dofs,
) -> Sums {
    debug_assert_eq!(inp.active.len(), inp.lat.rows.len());
    let out = StepOut {
        base: 0,
        un: un.view_mut(),
        v: v.view_mut(),
    };
    split_rows::<K, MEASURE>(inp, &inp.lat.rows, inp.active, out)
}

fn forces_leaf(lat: &Lattice, u: &DofsRef<'_>, rows: &[Row], base: usize, f: &mut DofsMut<'_>) {
    let mut tile = Tile::new();
    for row in rows {
        let mut a = 0;
        while a < row.len {
            let b = (a + TILE).min(row.len);
            tile_forces(lat, row, a, b, u, &mut tile);
            let l = row.start + a - base;
            let n = b - a;
            f.u1[l..l + n].copy_from_slice(&tile.f1[..n]);
            f.u2[l..l + n].copy_from_slice(&tile.f2[..n]);
            f.th[l..l + n].copy_from_slice(&tile.ft[..n]);
            a = b;
        }
    }
}

fn forces_split(lat: &Lattice, u: &DofsRef<'_>, rows: &[Row], base: usize, f: DofsMut<'_>) {
    let blocks: usize = rows.iter().map(|r| r.len).sum();
    if rows.len() < 2 || blocks <= GRAIN {
        let mut f = f;
        forces_leaf(lat, u, rows, base, &mut f);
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

/// The lattice forces F(u) on every block (N, N, N·m) into `f`.
pub fn forces(lat: &Lattice, u: &Dofs, f: &mut Dofs) {
    forces_split(lat, &u.view(), &lat.rows, 0, f.view_mut());
}

/// The lattice force on one block (N, N, N·m).
pub fn block_force(lat: &Lattice, u: &Dofs, n: usize) -> [f64; 3] {
    let r = lat.rows.partition_point(|r| r.start + r.len <= n);
    let row = &lat.rows[r];
    let k = n - row.start;
    let mut tile = Tile::new();
    tile_forces(lat, row, k, k + 1, &u.view(), &mut tile);
    [tile.f1[0], tile.f2[0], tile.ft[0]]
}

/// The potential energy U(u), J, summed contact by contact (each contact once: γ+ only, and
/// ground contacts) — the reference the kernel's −½ u·F is tested against.
pub fn potential_energy(lat: &Lattice, u: &Dofs) -> f64 {
    let mut e = 0.0;
    for row in &lat.rows {
        for seg in lat.row_segments(row) {
            let dc = &lat.contacts[seg.contact as usize];
            for k in seg.lo as usize..seg.hi as usize {
                let n = row.start + k;
                let me = [u.u1[n], u.u2[n], u.th[n]];
                e += match seg.target {
                    Target::Block(d) if dc.sign > 0 => {
                        let m = (n as isize + d) as usize;
                        dc.coeffs.energy(me, [u.u1[m], u.u2[m], u.th[m]])
                    }
                    Target::Block(_) => continue,
                    Target::Ground => dc.coeffs.ground_energy(me),
                };
            }
        }
    }
    e
}
