//! Cell-grid Verlet neighbour lists that keep contact history (SPEC §4).
//!
//! Pairs `(i, j)` with `i` a free sphere and `j > i` (free or wall) whose gap
//! is below the search distance (skin) are listed sorted by `(i, j)` in rows
//! (CSR: only j is stored). A rebuild is O(N): counting sort of spheres into
//! cells of edge at least `2 R_max + skin`, then a 27-cell search over a
//! copy of the positions and radii in cell order (a row's 3 x cells are one
//! contiguous range), four candidates at a time in AVX's lanes (two in
//! SSE2's), branch-free but for the pushes.
//!
//! Contact histories are sparse (a few % of listed pairs touch): each block
//! of free spheres ([`ForceBlock`]) owns a pool of histories, and a pair holds
//! the index of its slot in its block's pool ([`NO_HISTORY`] while it has
//! none). A rebuild carries the slot index of every pair that stays listed.

use wide::f64x2;

use super::boundary::Domain;
use super::boundary::periodic::WrappedImage;
use super::contact::ContactHistory;
use super::contact::lanes::{Lane, LaneVec3};
use super::particles::{Bodies, Vec3};
use super::team::with_team;

/// Slot index of a pair without contact history.
pub const NO_HISTORY: u32 = u32::MAX;

/// Marks a floor contact in [`Contact::j`].
pub const FLOOR: u32 = u32::MAX;

/// One touching contact of the last force evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Contact {
    /// Free sphere i.
    pub i: u32,
    /// Partner j (free or wall sphere), or [`FLOOR`].
    pub j: u32,
    /// Index of the pair in the list (unused for the floor).
    pub pair: u32,
    /// Contact force on sphere i [N] (j receives the opposite).
    pub force: Vec3,
    /// `n x F_t` on i [N]; torques are `(R_i - alpha/2) n x F_t` on i and
    /// `(R_j - alpha/2) n x F_t` on j.
    pub moment: Vec3,
    /// Overlap alpha > 0 [m].
    pub overlap: f64,
    /// Lever arms `(R_i - alpha/2, R_j - alpha/2)` [m] (0 for the floor's).
    pub lever: [f64; 2],
}

/// This step's contact force and torque on a free sphere, summed over its
/// contacts within its force block in pair order, then (in the drift) over
/// those from earlier blocks in contact order [N, N m]. Torques are
/// `l n x F_t` with the lever `l = R - alpha/2` (SPEC §4).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactSum {
    pub force: Vec3,
    pub torque: Vec3,
}

/// A contact whose partner j is a free sphere of a later force block than
/// i's: what it adds to j's [`ContactSum`] in the drift [N, N m].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LaterContact {
    pub j: u32,
    /// `-F`, the force on j.
    pub force_j: Vec3,
    /// `l_j n x F_t`, the torque on j.
    pub torque_j: Vec3,
}

/// Which spheres of a force block have a [`ContactSum`] this step (bit k:
/// the block's k-th sphere; words for the largest block); the others' sums
/// are stale.
pub type Touched = [u64; FORCE_BLOCK / 64];

impl ContactSum {
    /// The sum of no contact: -0 in every component, since `-0 + x` is
    /// `x`, bits and signed zeros included (and a kick by it changes no
    /// velocity).
    pub const START: ContactSum = ContactSum {
        force: Vec3::new(-0.0, -0.0, -0.0),
        torque: Vec3::new(-0.0, -0.0, -0.0),
    };

    /// Adds `force` and `torque` to the sum of the block's `k`-th sphere
    /// (`k < sums.len()`), which they start if `touched` lacks bit k (then
    /// set).
    ///
    /// Without a branch on the bit (which a dense bed's contacts make
    /// unpredictable): a sum not yet started is read as [`Self::START`].
    #[inline(always)]
    pub fn add(sums: &mut [Self], touched: &mut Touched, k: usize, force: Vec3, torque: Vec3) {
        let s = &mut sums[k];
        let (word, bit) = (k / 64, 1u64 << (k % 64));
        let started = touched[word] & bit != 0;
        touched[word] |= bit;
        let from = std::hint::select_unpredictable(started, &*s, &Self::START);
        *s = Self {
            force: from.force + force,
            torque: from.torque + torque,
        };
    }

    /// [`Self::add`] to a sum already started (every sum of a block begun
    /// at [`Self::START`], [`Self::start_all`]): the same bits, without
    /// the bit's load, test and store.
    #[inline(always)]
    pub fn add_started(sums: &mut [Self], k: usize, force: Vec3, torque: Vec3) {
        let s = &mut sums[k];
        *s = Self {
            force: s.force + force,
            torque: s.torque + torque,
        };
    }

    /// Starts every sum of `sums` (a block's) at [`Self::START`] and marks
    /// them all in `touched`: a dense block, where most spheres have a
    /// contact, then adds without the bits ([`Self::add_started`]). Out of
    /// line: inlined, it cost the dilute cell's pair loop its registers.
    #[inline(never)]
    pub fn start_all(sums: &mut [Self], touched: &mut Touched) {
        sums.fill(Self::START);
        for (k, word) in touched.iter_mut().enumerate() {
            *word = first_bits(sums.len(), k);
        }
    }

    /// Whether every sum of a chunk of `len` spheres is marked started.
    #[inline(always)]
    pub fn all_started(touched: &Touched, len: usize) -> bool {
        let want = |k: usize| first_bits(len, k);
        (0..touched.len()).all(|k| touched[k] & want(k) == want(k))
    }
}

/// Word k of the bits `0..len` of a [`Touched`].
#[inline(always)]
fn first_bits(len: usize, k: usize) -> u64 {
    match len.saturating_sub(64 * k) {
        0 => 0,
        n if n >= 64 => u64::MAX,
        n => (1u64 << n) - 1,
    }
}

/// The contact histories of one block of free spheres.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HistoryPool {
    /// History slots (free ones hold the default).
    pub slots: Vec<ContactHistory>,
    /// Free slot indices (last freed is reused first).
    pub free: Vec<u32>,
}

impl HistoryPool {
    /// A slot holding the default history.
    #[inline]
    pub fn take(&mut self) -> u32 {
        match self.free.pop() {
            Some(k) => k,
            None => {
                self.slots.push(ContactHistory::default());
                (self.slots.len() - 1) as u32
            }
        }
    }

    /// Resets slot `k` and returns it to the pool.
    #[inline]
    pub fn release(&mut self, k: u32) {
        self.slots[k as usize] = ContactHistory::default();
        self.free.push(k);
    }

    /// Slots in use.
    pub fn in_use(&self) -> usize {
        self.slots.len() - self.free.len()
    }
}

/// The neighbour list (CSR rows) with per-pair contact history, and the
/// contacts found by the last force evaluation.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct NeighbourList {
    /// Search distance added to `R_i + R_j` [m].
    pub skin: f64,
    /// Second member j of each pair; the pairs of free sphere i are
    /// `row_start[i]..row_start[i+1]`, sorted by j.
    pub partner: Vec<u32>,
    /// Per listed pair, the free sphere i whose row holds it (from
    /// `row_start`; made by [`Self::fill_owners`]).
    #[serde(skip)]
    pub owner: Vec<u32>,
    /// History slot of each pair in its block's pool, or [`NO_HISTORY`]
    /// (after a force evaluation: a slot exactly when the pair touches).
    pub slot: Vec<u32>,
    /// Row starts (length: free spheres + 1).
    pub row_start: Vec<u32>,
    /// Per free sphere i, a lower bound on [`Self::closure_bound`] before a
    /// pair of its row can touch [m] (f32, rounded down): the force pass
    /// skips the row's distance tests while the bound is below. Set when the
    /// row is tested, `closure_bound + min gap / 2` (below the bound when a
    /// pair touches); 0 after a build (test every row).
    #[serde(skip)]
    pub apart_until: Vec<f32>,
    /// `4 R_max + skin` at the last build [m]: a listed pair is closer than
    /// `2 R_max + skin` then, so `|d| + R_i + R_j` is below this plus twice
    /// the closure bound (radii grown included; 0 until a build: nothing is
    /// skipped).
    #[serde(skip)]
    pub pair_span: f64,
    /// Since the last build, the sum over steps of the largest displacement
    /// of any sphere, free or wall, plus the slide of the Lees–Edwards
    /// images and the largest radius growth [m]: a gap closes by at most
    /// twice its growth.
    #[serde(skip)]
    pub closure_bound: f64,
    /// Free spheres per block (set with the cell, not saved: it follows
    /// from the cell).
    #[serde(skip)]
    pub block: ForceBlock,
    /// Contact histories, one pool per block of free spheres.
    pub pools: Vec<HistoryPool>,
    /// Contacts of the last force evaluation, per block of
    /// free spheres ([`Self::block`]), in pair order (floor contacts after
    /// each sphere's pairs).
    pub contact_blocks: Vec<Vec<Contact>>,
    /// Per block, its contacts whose partner j is a free sphere of a later
    /// block, in contact order (scratch of the force pass, read by the
    /// drift).
    #[serde(skip)]
    pub later_contacts: Vec<Vec<LaterContact>>,
    /// Whether the last force evaluation left `contact_blocks` empty (a step
    /// without records, whose contacts no one reads): [`Self::contacts`]
    /// then panics.
    #[serde(skip)]
    pub contact_records_missing: bool,
    /// Per free sphere, its [`ContactSum`] (scratch: filled by the force
    /// pass, completed and applied by the drift; valid where
    /// `contact_touched` says).
    #[serde(skip)]
    pub contact_sums: Vec<ContactSum>,
    /// Per block, which spheres have a contact sum (scratch, as the sums).
    #[serde(skip)]
    pub contact_touched: Vec<Touched>,
    /// Per block, which spheres' floor histories may differ from the
    /// default: a clear bit is a history the force pass reset and has not
    /// written since (every bit set when sized, as after a checkpoint), so
    /// that a sphere off the floor costs a bit test, not a 56-byte store.
    #[serde(skip)]
    pub floor_touched: Vec<Touched>,
    /// Number of rebuilds so far.
    pub rebuilds: u64,
    // Scratch buffers reused between rebuilds (not saved in checkpoints).
    #[serde(skip)]
    cell_of: Vec<u32>,
    #[serde(skip)]
    cell_start: Vec<u32>,
    #[serde(skip)]
    cell_bodies: Vec<u32>,
    #[serde(skip)]
    cell_spheres: Vec<[f64; 4]>,
    #[serde(skip)]
    chunks: Vec<RowChunk>,
    #[serde(skip)]
    radius_scratch: Vec<f64>,
    #[serde(skip)]
    large: Vec<u32>,
}

/// At most this many spheres are searched apart from the cell grid
/// ([`LargeSpheres`]).
const MAX_LARGE: usize = 16;

/// The few largest spheres (an intruder), searched by a direct test against
/// every sphere, so that the cells need only fit the others: their edge is
/// `2 R_small + skin`, not `2 R_max + skin`. One phi = 2 intruder among 1-d
/// spheres made the annulus's cells 2 d wide, with ~250 candidates per
/// sphere for ~8 listed pairs.
#[derive(Clone, Copy)]
struct LargeSpheres<'a> {
    /// Largest radius of the others [m] (`R_max` when there are none).
    r_small: f64,
    /// Indices of the spheres with a radius above `r_small`, rising.
    index: &'a [u32],
}

impl LargeSpheres<'_> {
    #[inline]
    fn is_large(&self, radius: f64) -> bool {
        radius > self.r_small
    }
}

/// The radius below which every sphere but at most [`MAX_LARGE`] lies,
/// when that shrinks the cells' edge `2 R + skin` to at most 0.8 of
/// `2 R_max + skin` (else `R_max`: no sphere is set apart).
fn small_radius(radius: &[f64], r_max: f64, skin: f64, scratch: &mut Vec<f64>) -> f64 {
    if radius.len() <= 2 * MAX_LARGE {
        return r_max;
    }
    scratch.clear();
    scratch.extend_from_slice(radius);
    let k = radius.len() - MAX_LARGE - 1;
    let (_, &mut r, _) = scratch.select_nth_unstable_by(k, f64::total_cmp);
    if 2.0 * r + skin <= 0.8 * (2.0 * r_max + skin) {
        r
    } else {
        r_max
    }
}

/// Free spheres per force-pass block, the most ([`ForceBlock`]): fixed for
/// a cell, so that the order of contacts, and so every sum over them, does
/// not depend on the thread count. 128, not 256: a dense bed's bottom blocks
/// hold most contacts, and finer blocks let the threads' runs of blocks
/// balance.
pub const FORCE_BLOCK: usize = 128;

/// Free spheres per force block of a small bed on a floor ([`ForceBlock::for_cell`]).
pub const SMALL_BED_FORCE_BLOCK: usize = 64;

/// Free spheres per force-pass block of a cell (a power of two, at most
/// [`FORCE_BLOCK`]): [`FORCE_BLOCK`], or [`SMALL_BED_FORCE_BLOCK`] for a bed
/// on a floor with fewer than 8 blocks of [`FORCE_BLOCK`]. Such a bed (~1.5
/// contacts a sphere, most in its lowest blocks) gives 2 threads too few
/// blocks to balance: the 706-sphere annulus (482 free) stepped 1.17-1.25x
/// faster on 2 threads with blocks of 64 (1.01x on 1), while the dilute
/// Couette cell (1565 free, ~0.01 contacts a sphere) lost 7.6 % on 1 thread
/// to the blocks' fixed costs (session 23). The sums, and so the bits, depend
/// on the block: it follows from the cell alone.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ForceBlock(usize);

impl ForceBlock {
    /// The block of a cell of `n_free` free spheres, on a floor or not.
    pub fn for_cell(n_free: usize, floor: bool) -> Self {
        if floor && n_free < 8 * FORCE_BLOCK {
            Self(SMALL_BED_FORCE_BLOCK)
        } else {
            Self(FORCE_BLOCK)
        }
    }

    /// Free spheres per block.
    #[inline(always)]
    pub fn get(self) -> usize {
        self.0
    }

    /// `log2` of [`Self::get`]: sphere `i` is in block `i >> shift`.
    #[inline(always)]
    pub fn shift(self) -> u32 {
        self.0.trailing_zeros()
    }

    /// Free spheres `lo..hi` of the blocks `blocks`, of `n_free` in all.
    #[inline(always)]
    pub fn spheres(self, blocks: std::ops::Range<usize>, n_free: usize) -> (usize, usize) {
        let b = self.0;
        ((blocks.start * b).min(n_free), (blocks.end * b).min(n_free))
    }
}

impl Default for ForceBlock {
    fn default() -> Self {
        Self(FORCE_BLOCK)
    }
}

/// [`FORCE_BLOCK`] of checkpoint format 5 (sessions before 15).
pub const FORCE_BLOCK_OF_FORMAT_5: usize = 256;

/// Rows of one fixed block of free spheres, built as one piece of the team.
#[derive(Clone, Debug, Default)]
struct RowChunk {
    partner: Vec<u32>,
    slot: Vec<u32>,
    row_len: Vec<u32>,
    scratch: Vec<u32>,
}

/// Cell grid geometry.
#[derive(Clone, Copy, Debug)]
struct Grid {
    lo: Vec3,
    width: Vec3,
    n: [usize; 3],
}

impl Grid {
    /// Cells of edge >= `min_width`; at most `max_cells` cells in all (a sparse
    /// cell, e.g. a small cluster in a large box, gets wider cells, never a huge grid).
    fn new(domain: &Domain, min_width: f64, max_cells: usize) -> Self {
        let mut n = [1usize; 3];
        let mut width = Vec3::zeros();
        for (k, l) in n.iter_mut().zip(domain.lengths.iter()) {
            *k = ((l / min_width).floor() as usize).clamp(1, 1 << 10);
        }
        while n[0] * n[1] * n[2] > max_cells.max(27) {
            let widest = (0..3).max_by_key(|&a| n[a]).unwrap_or(0);
            n[widest] = n[widest].div_ceil(2);
        }
        for a in 0..3 {
            width[a] = domain.lengths[a] / n[a] as f64;
        }
        Self {
            lo: domain.lo,
            width,
            n,
        }
    }

    #[inline]
    fn coord(&self, p: &Vec3) -> [usize; 3] {
        let mut c = [0usize; 3];
        for a in 0..3 {
            // Truncation equals floor here (negative k maps to 0); floor() is a
            // library call on baseline x86-64.
            let k = (p[a] - self.lo[a]) / self.width[a];
            // Clamped as f64, then one conversion (`as usize` is a
            // branchy sequence on x86-64); NaN maps to 0 as before.
            c[a] = if k > 0.0 {
                k.min((self.n[a] - 1) as f64) as u32 as usize
            } else {
                0
            };
        }
        c
    }

    #[inline]
    fn index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.n[1] + c[1]) * self.n[0] + c[0]
    }

    fn len(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// Whether neighbour row `cy` of row `c1` is reached through y into a
    /// sliding image (every row, when there are fewer than 3).
    #[inline]
    fn slides_through(&self, domain: &Domain, c1: usize, cy: usize) -> bool {
        domain.sliding.is_active() && (self.n[1] < 3 || c1.abs_diff(cy) > 1)
    }

    /// Neighbour coordinates along one axis (deduplicated).
    #[inline]
    fn axis_neighbours(&self, c: usize, a: usize, periodic: bool) -> ([usize; 3], usize) {
        let n = self.n[a];
        let mut out = [0usize; 3];
        let mut len = 0;
        for off in [-1i64, 0, 1] {
            let k = c as i64 + off;
            // `k.rem_euclid(n)` for `-1 <= k <= n` (no division).
            let k = if periodic {
                (if k < 0 {
                    k + n as i64
                } else if k >= n as i64 {
                    k - n as i64
                } else {
                    k
                }) as usize
            } else if k < 0 || k >= n as i64 {
                continue;
            } else {
                k as usize
            };
            if !out[..len].contains(&k) {
                out[len] = k;
                len += 1;
            }
        }
        (out, len)
    }
}

/// Spheres sorted by cell (read-only view for the rebuild tasks).
struct CellIndex<'a> {
    grid: Grid,
    start: &'a [u32],
    bodies: &'a [u32],
    /// `[x, y, z, R]` of `bodies[k]` (contiguous reads in the search).
    sphere: &'a [[f64; 4]],
    /// The cell's minimum image for wrapped positions (the search's).
    image: WrappedImage,
}

/// The runs of consecutive cells in `xs` (sorted but for one wrap), as
/// `(first, last)`: at most 2 for 3 cells.
#[inline]
fn runs(xs: &[usize]) -> impl Iterator<Item = (usize, usize)> + '_ {
    let mut k = 0;
    std::iter::from_fn(move || {
        let first = *xs.get(k)?;
        let mut last = first;
        k += 1;
        while k < xs.len() && xs[k] == last + 1 {
            last += 1;
            k += 1;
        }
        Some((first, last))
    })
}

/// The spheres `j > i` but the large ones in the cells around free sphere
/// `i` (at `pi`, radius `ri`) within `R_i + R_j + skin`, pushed to `row`.
#[inline(always)]
fn cell_candidates<T: Lane, const Y_PERIODIC: bool>(
    s: &Search,
    (i, pi, ri): (usize, &Vec3, f64),
    row: &mut Vec<u32>,
) {
    let (cells, domain) = (s.cells, s.domain);
    let grid = &cells.grid;
    let c = grid.coord(pi);
    let (xs, nx) = grid.axis_neighbours(c[0], 0, domain.periodic[0]);
    let (ys, ny) = grid.axis_neighbours(c[1], 1, domain.periodic[1]);
    let (zs, nz) = grid.axis_neighbours(c[2], 2, domain.periodic[2]);
    let centre = Centre {
        i,
        p: LaneVec3::gather(|_| pi),
        r: T::splat(ri),
    };
    let within = (cells.image, s.large.r_small, s.skin);
    for &cz in &zs[..nz] {
        for &cy in &ys[..ny] {
            if grid.slides_through(domain, c[1], cy) {
                // The row lies across y in a sliding image: its
                // neighbours can be in any x cell.
                let near = cells.row_of_cells(0, grid.n[0] - 1, cy, cz);
                near_lanes::<T, Y_PERIODIC>(near, &centre, within, row);
            } else {
                for (first, last) in runs(&xs[..nx]) {
                    let near = cells.row_of_cells(first, last, cy, cz);
                    near_lanes::<T, Y_PERIODIC>(near, &centre, within, row);
                }
            }
        }
    }
}

impl CellIndex<'_> {
    /// The spheres (and their `[x, y, z, R]`) of cells `first..=last` of
    /// one row (y, z): consecutive cells are contiguous in the cell order.
    #[inline(always)]
    fn row_of_cells(
        &self,
        first: usize,
        last: usize,
        cy: usize,
        cz: usize,
    ) -> (&[u32], &[[f64; 4]]) {
        let range = self.start[self.grid.index([first, cy, cz])] as usize
            ..self.start[self.grid.index([last, cy, cz]) + 1] as usize;
        (&self.bodies[range.clone()], &self.sphere[range])
    }
}

/// The sphere whose row is searched, in lanes.
struct Centre<T> {
    i: usize,
    p: LaneVec3<T>,
    r: T,
}

/// Pushes to `row` the spheres `j > i` of `bodies` (with their `[x, y, z,
/// R]` in `spheres`) that are not large (`R <= r_small`) and within
/// `R_i + R_j + skin` of the centre: `T::N` at a time, branch-free but for
/// the pushes (the rows hold ~1 in 10 of the candidates). A last chunk
/// with fewer repeats its last candidate in the other lanes (masked out).
/// Each lane's test is the scalar's: `|d|^2 < ((R_i + R_j) + skin)^2`
/// with `d` the minimum image.
#[inline(always)]
fn near_lanes<T: Lane, const Y_PERIODIC: bool>(
    (bodies, spheres): (&[u32], &[[f64; 4]]),
    centre: &Centre<T>,
    (image, r_small, skin): (WrappedImage, f64, f64),
    row: &mut Vec<u32>,
) {
    let n = bodies.len().min(spheres.len());
    let mut c = 0;
    while c < n {
        let m = (n - c).min(T::N);
        let at = |l: usize| c + l.min(m - 1);
        let q = |l: usize| &spheres[at(l)];
        let [x, y, z, r] = T::gather4(q);
        let p = LaneVec3 { x, y, z };
        let j = T::from_fn(|l| f64::from(bodies[at(l)]));
        let d = image.apply_lanes::<T, Y_PERIODIC>(p.sub(centre.p));
        let reach = centre.r + r + T::splat(skin);
        let near = d.dot(d).cmp_lt(reach * reach);
        let small = r.cmp_le(T::splat(r_small));
        let after = j.cmp_gt(T::splat(centre.i as f64));
        let mut keep = (near & small & after).mask_bits() & ((1 << m) - 1);
        while keep != 0 {
            row.push(bodies[c + keep.trailing_zeros() as usize]);
            keep &= keep - 1;
        }
        c += T::N;
    }
}

/// The previous list (read-only view for the rebuild tasks).
struct OldList<'a> {
    partner: &'a [u32],
    slot: &'a [u32],
    row_start: &'a [u32],
}

/// What every row search of a rebuild reads.
#[derive(Clone, Copy)]
struct Search<'a> {
    bodies: &'a Bodies,
    domain: &'a Domain,
    cells: &'a CellIndex<'a>,
    large: LargeSpheres<'a>,
    old: &'a OldList<'a>,
    skin: f64,
    /// Whether the CPU has AVX (and the search runs in its lanes).
    avx: bool,
}

impl RowChunk {
    /// [`Self::build_lanes`] in four lanes where [`Search::avx`], else in
    /// two (the rows are the same).
    fn build(&mut self, range: std::ops::Range<usize>, s: &Search, pool: &mut HistoryPool) {
        #[cfg(target_arch = "x86_64")]
        if s.avx {
            // SAFETY: the CPU has AVX.
            return unsafe { self.build_avx(range, s, pool) };
        }
        self.build_periodic::<f64x2>(range, s, pool);
    }

    /// [`Self::build_periodic`] in AVX's four lanes.
    ///
    /// # Safety
    /// The CPU has AVX.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    #[inline(never)]
    unsafe fn build_avx(
        &mut self,
        range: std::ops::Range<usize>,
        s: &Search,
        pool: &mut HistoryPool,
    ) {
        self.build_periodic::<super::contact::lanes_avx::F64x4>(range, s, pool);
    }

    #[inline(always)]
    fn build_periodic<T: Lane>(
        &mut self,
        range: std::ops::Range<usize>,
        s: &Search,
        pool: &mut HistoryPool,
    ) {
        if s.cells.image.y_periodic() {
            self.build_lanes::<T, true>(range, s, pool);
        } else {
            self.build_lanes::<T, false>(range, s, pool);
        }
    }

    /// Builds the sorted rows of free spheres `range` with their carried
    /// history slots; slots of pairs that leave the list go back to `pool`.
    #[inline(always)]
    fn build_lanes<T: Lane, const Y_PERIODIC: bool>(
        &mut self,
        range: std::ops::Range<usize>,
        s: &Search,
        pool: &mut HistoryPool,
    ) {
        let Search {
            bodies,
            domain,
            large,
            old,
            skin,
            ..
        } = *s;
        self.partner.clear();
        self.slot.clear();
        self.row_len.clear();
        for i in range {
            let row = &mut self.scratch;
            row.clear();
            let pi = bodies.position[i];
            let ri = bodies.radius[i];
            // `j` within `R_i + R_j + skin` of sphere i.
            let near = |pj: Vec3, rj: f64| {
                let d = domain.min_image_wrapped(pj - pi);
                let reach = ri + rj + skin;
                d.norm_squared() < reach * reach
            };
            if large.is_large(ri) {
                // Beyond the cells' reach: every sphere after it.
                let others = bodies.position.iter().zip(&bodies.radius).enumerate();
                row.extend(
                    others
                        .skip(i + 1)
                        .filter(|&(_, (&pj, &rj))| near(pj, rj))
                        .map(|(j, _)| j as u32),
                );
            } else {
                cell_candidates::<T, Y_PERIODIC>(s, (i, &pi, ri), row);
                let after = large.index.iter().filter(|&&j| j as usize > i);
                row.extend(after.filter(|&&j| {
                    let j = j as usize;
                    near(bodies.position[j], bodies.radius[j])
                }));
            }
            row.sort_unstable();
            // Merge with the old row of i (both sorted by j).
            let (o_lo, o_hi) = if old.row_start.is_empty() {
                (0, 0)
            } else {
                (old.row_start[i] as usize, old.row_start[i + 1] as usize)
            };
            let mut k_old = o_lo;
            for &j in row.iter() {
                while k_old < o_hi && old.partner[k_old] < j {
                    if old.slot[k_old] != NO_HISTORY {
                        pool.release(old.slot[k_old]);
                    }
                    k_old += 1;
                }
                let h = if k_old < o_hi && old.partner[k_old] == j {
                    k_old += 1;
                    old.slot[k_old - 1]
                } else {
                    NO_HISTORY
                };
                self.partner.push(j);
                self.slot.push(h);
            }
            for &h in &old.slot[k_old..o_hi] {
                if h != NO_HISTORY {
                    pool.release(h);
                }
            }
            self.row_len.push(row.len() as u32);
        }
    }
}

impl NeighbourList {
    pub fn new(skin: f64) -> Self {
        Self {
            skin,
            ..Default::default()
        }
    }

    /// Number of pairs currently listed.
    pub fn len(&self) -> usize {
        self.partner.len()
    }

    pub fn is_empty(&self) -> bool {
        self.partner.is_empty()
    }

    /// Listed pairs `(i, j)` in list order.
    pub fn pairs(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        self.row_start
            .windows(2)
            .enumerate()
            .flat_map(move |(i, w)| {
                self.partner[w[0] as usize..w[1] as usize]
                    .iter()
                    .map(move |&j| (i as u32, j))
            })
    }

    /// Sphere–sphere contacts of the last force evaluation, in pair order.
    ///
    /// # Panics
    /// After a step without contact records
    /// (`Simulation::step_with_records(false)`): a reader of the
    /// contacts must be on a recorded step.
    pub fn contacts(&self) -> impl Iterator<Item = &Contact> + '_ {
        self.contact_records()
            .iter()
            .flatten()
            .filter(|c| c.j != FLOOR)
    }

    /// The contacts of the last force evaluation per block of
    /// free spheres ([`Self::block`]), in pair order (floor contacts after
    /// each sphere's pairs).
    ///
    /// # Panics
    /// As [`Self::contacts`].
    pub fn contact_records(&self) -> &[Vec<Contact>] {
        assert!(
            !self.contact_records_missing,
            "contact records read after a step that wrote none"
        );
        &self.contact_blocks
    }

    /// The contact of listed pair `k` in the last force evaluation, if it touched.
    pub fn contact_of_pair(&self, k: usize) -> Option<&Contact> {
        self.contacts().find(|c| c.pair as usize == k)
    }

    /// History of listed pair `k` of free sphere `i` (`None`: no history).
    pub fn history_of_pair(&self, i: usize, k: usize) -> Option<&ContactHistory> {
        let slot = *self.slot.get(k)?;
        (slot != NO_HISTORY).then(|| &self.pools[i >> self.block.shift()].slots[slot as usize])
    }

    /// Pairs `(i, j)` with a contact history, in list order.
    pub fn histories(&self) -> impl Iterator<Item = (u32, u32, &ContactHistory)> + '_ {
        self.pairs()
            .enumerate()
            .filter_map(|(k, (i, j))| Some((i, j, self.history_of_pair(i as usize, k)?)))
    }

    /// Clears every contact history.
    pub fn clear_histories(&mut self) {
        self.slot.iter_mut().for_each(|s| *s = NO_HISTORY);
        self.pools
            .iter_mut()
            .for_each(|p| *p = HistoryPool::default());
    }

    /// Whether the rows fit `slot` (from 0, non-decreasing, to its length)
    /// and every history slot lies in its pool, the pools being per block
    /// of `block` free spheres.
    pub fn slots_fit_pools(&self, block: usize) -> bool {
        let rows = &self.row_start;
        block > 0
            && rows.first().is_some_and(|&e| e == 0)
            && rows.last().is_some_and(|&e| e as usize == self.slot.len())
            && rows.windows(2).all(|w| w[0] <= w[1])
            && rows.windows(2).enumerate().all(|(i, w)| {
                let pool = self.pools.get(i / block);
                self.slot[w[0] as usize..w[1] as usize]
                    .iter()
                    .all(|&s| s == NO_HISTORY || pool.is_some_and(|p| (s as usize) < p.slots.len()))
            })
    }

    /// Regroups the history pools and last contacts of a list laid out in
    /// blocks of `old_block` free spheres into blocks of `new_block` (a
    /// checkpoint written with another block); each pair keeps its history.
    /// [`Self::block`] is left to the caller, who knows the cell. Leaves a
    /// list whose slots do not fit its pools unchanged (the consistency
    /// check then names it).
    pub fn regroup(&mut self, old_block: usize, new_block: usize) {
        let n_dyn = self.row_start.len().saturating_sub(1);
        if old_block == new_block || new_block == 0 || !self.slots_fit_pools(old_block) {
            return;
        }
        let old_pools = std::mem::take(&mut self.pools);
        self.pools = vec![HistoryPool::default(); n_dyn.div_ceil(new_block)];
        for i in 0..n_dyn {
            let row = self.row(i);
            let (old, new) = (&old_pools[i / old_block], &mut self.pools[i / new_block]);
            for k in row {
                let s = self.slot[k];
                if s != NO_HISTORY {
                    new.slots.push(old.slots[s as usize]);
                    self.slot[k] = (new.slots.len() - 1) as u32;
                }
            }
        }
        let contacts: Vec<Contact> = self.contact_blocks.drain(..).flatten().collect();
        self.contact_blocks = vec![Vec::new(); self.pools.len()];
        for c in contacts {
            if let Some(block) = self.contact_blocks.get_mut(c.i as usize / new_block) {
                block.push(c);
            }
        }
    }

    /// Rebuilds the list from the current positions, keeping histories of listed pairs.
    pub fn rebuild(&mut self, bodies: &Bodies, domain: &Domain) {
        self.rebuild_in(bodies, domain, super::contact::lanes_avx::available());
    }

    /// [`Self::rebuild`], the rows searched in AVX's four lanes if `avx`
    /// (the CPU has it), else in two (the same rows).
    fn rebuild_in(&mut self, bodies: &Bodies, domain: &Domain, avx: bool) {
        // The AVX search runs only where the CPU has AVX (`RowChunk::build`).
        assert!(!avx || super::contact::lanes_avx::available());
        let n_dyn = bodies.n_dynamic;
        let n_all = bodies.len();
        let r_max = bodies.max_radius();
        let r_small = small_radius(&bodies.radius, r_max, self.skin, &mut self.radius_scratch);
        self.large.clear();
        self.large
            .extend((0..n_all as u32).filter(|&j| bodies.radius[j as usize] > r_small));
        let large = LargeSpheres {
            r_small,
            index: &self.large,
        };
        let grid = Grid::new(domain, 2.0 * r_small + self.skin, 8 * n_all + 64);

        // Counting sort of all spheres into cells.
        self.cell_of.clear();
        self.cell_of.extend(
            bodies
                .position
                .iter()
                .map(|p| grid.index(grid.coord(p)) as u32),
        );
        self.cell_start.clear();
        self.cell_start.resize(grid.len() + 1, 0);
        for &c in &self.cell_of {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..grid.len() {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.cell_bodies.clear();
        self.cell_bodies.resize(n_all, 0);
        {
            let mut fill: Vec<u32> = self.cell_start[..grid.len()].to_vec();
            for (b, &c) in self.cell_of.iter().enumerate() {
                self.cell_bodies[fill[c as usize] as usize] = b as u32;
                fill[c as usize] += 1;
            }
        }
        self.cell_spheres.clear();
        self.cell_spheres.extend(self.cell_bodies.iter().map(|&b| {
            let (p, r) = (bodies.position[b as usize], bodies.radius[b as usize]);
            [p.x, p.y, p.z, r]
        }));

        let block = self.block.get();
        let n_blocks = n_dyn.div_ceil(block);
        if self.row_start.len() != n_dyn + 1 || self.pools.len() != n_blocks {
            // Other spheres: nothing to carry over.
            self.partner.clear();
            self.slot.clear();
            self.row_start.clear();
            self.pools.clear();
            self.pools.resize_with(n_blocks, HistoryPool::default);
        }
        if self.chunks.len() < n_blocks {
            self.chunks.resize_with(n_blocks, RowChunk::default);
        }
        // Rows in parallel, one piece per block of spheres; each row's history
        // slots are carried over from the old row of the same sphere. The
        // current list is read in place, then overwritten.
        {
            let cells = CellIndex {
                grid,
                start: &self.cell_start,
                bodies: &self.cell_bodies,
                sphere: &self.cell_spheres,
                image: domain.wrapped_image(),
            };
            let old = OldList {
                partner: &self.partner,
                slot: &self.slot,
                row_start: &self.row_start,
            };
            let search = Search {
                bodies,
                domain,
                cells: &cells,
                large,
                old: &old,
                skin: self.skin,
                avx,
            };
            let blocks = self.chunks[..n_blocks]
                .iter_mut()
                .zip(self.pools.iter_mut())
                .enumerate()
                .collect();
            with_team(|team| {
                team.map(blocks, |(c, (chunk, pool))| {
                    let lo = c * block;
                    let hi = (lo + block).min(n_dyn);
                    chunk.build(lo..hi, &search, pool);
                })
            });
        }
        // Concatenate in block order.
        self.partner.clear();
        self.slot.clear();
        self.row_start.clear();
        self.row_start.reserve(n_dyn + 1);
        for chunk in &self.chunks[..n_blocks] {
            let mut at = self.partner.len() as u32;
            for &len in &chunk.row_len {
                self.row_start.push(at);
                at += len;
            }
            self.partner.extend_from_slice(&chunk.partner);
            self.slot.extend_from_slice(&chunk.slot);
        }
        self.row_start.push(self.partner.len() as u32);
        self.apart_until.clear();
        self.apart_until.resize(n_dyn, 0.0);
        self.closure_bound = 0.0;
        self.pair_span = 4.0 * r_max + self.skin;
        // Pair indices change: the last evaluation's contacts are void.
        self.contact_blocks.resize_with(n_blocks, Vec::new);
        self.contact_blocks.iter_mut().for_each(Vec::clear);
        self.rebuilds += 1;
        self.fill_owners();
    }

    /// [`Self::owner`] from the rows ([`Self::pairs`]).
    pub fn fill_owners(&mut self) {
        let mut owner = std::mem::take(&mut self.owner);
        owner.clear();
        owner.extend(self.pairs().map(|(i, _)| i));
        self.owner = owner;
    }

    /// Pairs of free sphere `i` as first member.
    #[inline]
    pub fn row(&self, i: usize) -> std::ops::Range<usize> {
        self.row_start[i] as usize..self.row_start[i + 1] as usize
    }

    /// Index of pair `(i, j)` if listed.
    pub fn find(&self, i: usize, j: usize) -> Option<usize> {
        let row = self.row(i);
        self.partner[row.clone()]
            .binary_search(&(j as u32))
            .ok()
            .map(|k| row.start + k)
    }
}

#[cfg(test)]
mod tests {
    use super::{
        ContactSum, FORCE_BLOCK, ForceBlock, NeighbourList, SMALL_BED_FORCE_BLOCK, Touched, runs,
        small_radius,
    };
    use crate::engine::boundary::Domain;
    use crate::engine::particles::{Bodies, Vec3};
    use rand::{Rng, SeedableRng};

    /// A dense block's sums started at -0 and added without the bits give
    /// the bits of the added-with-bits sums (signed zeros included), and
    /// mark exactly the block's spheres.
    #[test]
    fn sums_started_at_minus_zero_match_the_bit_tested_sums() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(5);
        for len in [1, 63, 64, 65, 100, FORCE_BLOCK] {
            let mut with_bits = vec![ContactSum::default(); len];
            let mut started = vec![ContactSum::default(); len];
            let (mut bits, mut all) = (Touched::default(), Touched::default());
            ContactSum::start_all(&mut started, &mut all);
            for k in 0..FORCE_BLOCK {
                assert_eq!(
                    all[k / 64] >> (k % 64) & 1 == 1,
                    k < len,
                    "len {len}, bit {k}"
                );
            }
            assert!(ContactSum::all_started(&all, len));
            let value = |rng: &mut rand::rngs::StdRng| match rng.gen_range(0..4) {
                0 => 0.0,
                1 => -0.0,
                _ => rng.gen_range(-1.0..1.0),
            };
            for _ in 0..3 * len {
                let k = rng.gen_range(0..len);
                let mut value = || value(&mut rng);
                let f = Vec3::new(value(), value(), value());
                let t = Vec3::new(value(), value(), value());
                ContactSum::add(&mut with_bits, &mut bits, k, f, t);
                ContactSum::add_started(&mut started, k, f, t);
            }
            for k in 0..len {
                let (a, b) = (&with_bits[k], &started[k]);
                if bits[k / 64] >> (k % 64) & 1 == 0 {
                    assert!(
                        b.force
                            .iter()
                            .chain(&b.torque)
                            .all(|x| x.to_bits() == (-0.0f64).to_bits())
                    );
                    continue;
                }
                let same =
                    |x: &Vec3, y: &Vec3| x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits());
                assert!(
                    same(&a.force, &b.force) && same(&a.torque, &b.torque),
                    "sphere {k}"
                );
            }
            all[(len - 1) / 64] &= !(1 << ((len - 1) % 64));
            assert!(!ContactSum::all_started(&all, len));
        }
    }

    /// Blocks of 64 for a bed on a floor below 8 blocks of 128, else 128;
    /// the shift is the block's log2.
    #[test]
    fn a_small_bed_on_a_floor_gets_blocks_of_64() {
        let block = |n, floor| ForceBlock::for_cell(n, floor).get();
        assert_eq!(block(482, true), SMALL_BED_FORCE_BLOCK);
        assert_eq!(block(1023, true), SMALL_BED_FORCE_BLOCK);
        assert_eq!(block(1024, true), FORCE_BLOCK);
        assert_eq!(block(482, false), FORCE_BLOCK);
        assert_eq!(block(3856, true), FORCE_BLOCK);
        for (n, floor) in [(482, true), (482, false)] {
            let b = ForceBlock::for_cell(n, floor);
            assert_eq!(1 << b.shift(), b.get());
        }
        assert_eq!(ForceBlock::default().get(), FORCE_BLOCK);
    }

    /// 600 free spheres of radius 0.5 and three of 1.0, 40 wall spheres of
    /// 0.5 (one of 1.2), in a 12 x 10 x 12 box periodic in x and z.
    fn spheres_with_intruders() -> (Bodies, Domain) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let lengths = Vec3::new(12.0, 10.0, 12.0);
        let mut at = || Vec3::from_fn(|a, _| rng.gen_range(0.0..lengths[a]));
        let mut b = Bodies::default();
        for k in 0..603 {
            let r = if k % 200 == 7 { 1.0 } else { 0.5 };
            b.push_dynamic(at(), r, 1.0, 0);
        }
        for k in 0..40 {
            b.push_wall(at(), Vec3::zeros(), if k == 3 { 1.2 } else { 0.5 }, 1.0);
        }
        let domain = Domain {
            lo: Vec3::zeros(),
            lengths,
            periodic: [true, false, true],
            sliding: Default::default(),
        };
        (b, domain)
    }

    /// The few large spheres are searched apart, and the list is every pair
    /// `j > i` within `R_i + R_j + skin`, as a test of all pairs gives it.
    #[test]
    fn large_spheres_apart_list_every_pair_in_reach() {
        let (b, domain) = spheres_with_intruders();
        let skin = 0.1;
        let r_small = small_radius(&b.radius, b.max_radius(), skin, &mut Vec::new());
        assert_eq!(r_small, 0.5, "the four large spheres are set apart");
        let listed = |avx: bool| {
            let mut list = NeighbourList::new(skin);
            list.rebuild_in(&b, &domain, avx);
            list.pairs().collect::<Vec<(u32, u32)>>()
        };
        let mut all = Vec::new();
        for i in 0..b.n_dynamic {
            for j in i + 1..b.len() {
                let d = domain.min_image(b.position[j] - b.position[i]);
                let reach = b.radius[i] + b.radius[j] + skin;
                if d.norm_squared() < reach * reach {
                    all.push((i as u32, j as u32));
                }
            }
        }
        let large_pairs = all
            .iter()
            .filter(|&&(i, j)| b.radius[i as usize] > 0.5 || b.radius[j as usize] > 0.5);
        assert!(
            large_pairs.count() > 20,
            "the test must see large spheres' pairs"
        );
        // The search in two lanes, and in four where the CPU has AVX.
        assert_eq!(listed(false), all);
        if crate::engine::contact::lanes_avx::available() {
            assert_eq!(listed(true), all);
        }
    }

    /// Polydisperse radii within 20 %: no sphere is set apart.
    #[test]
    fn close_radii_keep_one_grid() {
        let radius: Vec<f64> = (0..100).map(|k| 0.5 + 0.001 * k as f64).collect();
        assert_eq!(small_radius(&radius, 0.599, 0.1, &mut Vec::new()), 0.599);
    }

    #[test]
    fn runs_join_consecutive_cells() {
        let check = |xs: &[usize], want: &[(usize, usize)]| {
            assert_eq!(runs(xs).collect::<Vec<_>>(), want, "{xs:?}");
        };
        check(&[3, 4, 5], &[(3, 5)]);
        check(&[9, 0, 1], &[(9, 9), (0, 1)]);
        check(&[8, 9, 0], &[(8, 9), (0, 0)]);
        check(&[1, 0], &[(1, 1), (0, 0)]);
        check(&[4, 5], &[(4, 5)]);
        check(&[0], &[(0, 0)]);
    }
}
