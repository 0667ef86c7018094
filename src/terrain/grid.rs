//! The base terrain and the sparse soil height grid of the SCM (DESIGN.md §6.1).
//!
//! **Base frame.** z up, origin at the world origin. For a flat base or a DEM it is the world
//! frame. For a plane of slope α it is the world frame rotated about y by −α, so that +x of
//! the base frame points uphill: x̂_b = (cos α, 0, sin α)_w, ẑ_b = (−sin α, 0, cos α)_w (the
//! base normal). Heights (`z0`, `z_ref`) and sinkage (`z_p`) are measured along ẑ_b.
//!
//! **Grid.** Spacing h over the base plane; node (i, j) sits at base coordinates (i·h, j·h).
//! Indices are `i64`: a 1 km × 1 km terrain at 1 cm (1e10 nodes in extent) is fine, and
//! memory grows only with the touched area. Nodes are stored in square tiles of
//! [`TILE_SIZE`]² nodes, allocated on first touch from a pool (reused after
//! [`SoilGrid::reset`]) and found through an Fx-style hash of the tile coordinates; the
//! mutating accessors cache the last tile. An untouched node reads as pristine: z_ref = z0
//! from the base shape, z_p = sigma_y = 0, no shear, not in contact.

use std::collections::HashMap;
use std::fmt;
use std::hash::{BuildHasherDefault, Hasher};

use nalgebra::{Point3, Rotation3, Vector3};

use super::dem::Dem;
use crate::error::Error;

/// Nodes per tile side. 32 × 32 nodes of 64 bytes: a 64 KiB tile, 0.32 m square at 1 cm.
pub const TILE_SIZE: usize = 32;
const TILE_SHIFT: u32 = TILE_SIZE.trailing_zeros();
const TILE_MASK: i64 = TILE_SIZE as i64 - 1;
const TILE_NODES: usize = TILE_SIZE * TILE_SIZE;

/// The undeformed terrain under the soil grid.
#[derive(Debug, Clone, PartialEq)]
pub enum BaseShape {
    /// The plane z = 0 of the world.
    Flat,
    /// A plane through the world origin rising along +x at `slope` (rad). Range (−90°, 90°).
    Plane { slope: f64 },
    /// A DEM over the world x-y plane (the base frame is the world frame); z0 is its bilinear
    /// elevation, flat beyond its edges (see [`Dem::elevation`]).
    Dem(Dem),
}

impl BaseShape {
    /// Base elevation z0 (m, along the base normal) at base coordinates (x, y).
    pub fn elevation(&self, x_b: f64, y_b: f64) -> f64 {
        match self {
            BaseShape::Flat | BaseShape::Plane { .. } => 0.0,
            BaseShape::Dem(dem) => dem.elevation(x_b, y_b),
        }
    }
}

/// The soil state at one grid node (DESIGN.md §6.1). Lengths in m along the base normal,
/// stress in Pa.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Node {
    /// Surface height before the run (m); never changed.
    pub z0: f64,
    /// Reference surface (m): z0 plus deposited minus eroded soil.
    pub z_ref: f64,
    /// Plastic sinkage below z_ref (m), ≥ 0, never decreasing while loaded.
    pub z_p: f64,
    /// The pressure the node has yielded at (Pa).
    pub sigma_y: f64,
    /// Thickness (m) of loose soil on top of the column: deposited or eroded onto it and not
    /// yet pressed into the soil below (DESIGN.md §6.8). It is part of z_ref − z_p.
    pub loose: f64,
    /// How far that loose layer has been pressed so far (m): its own Bekker sinkage.
    pub loose_sink: f64,
    /// Janosi shear displacement j (m), a 3-vector in the world frame.
    pub shear: [f64; 3],
    /// Whether an object was in contact at this node when last committed.
    pub in_contact: bool,
    /// The step at which an object was last in contact here (0: never); the SCM uses it to
    /// tell a node entering contact (its shear starts from zero) from one staying in contact.
    pub stamp: u32,
}

impl Node {
    /// The untouched state over a base elevation z0.
    pub const fn pristine(z0: f64) -> Self {
        Self {
            z0,
            z_ref: z0,
            z_p: 0.0,
            sigma_y: 0.0,
            loose: 0.0,
            loose_sink: 0.0,
            shear: [0.0; 3],
            in_contact: false,
            stamp: 0,
        }
    }

    /// Height of the soil surface (m, along the base normal): z_ref − z_p.
    pub fn surface(&self) -> f64 {
        self.z_ref - self.z_p
    }

    /// Does this node hold nothing beyond the pristine state over `z0`? (Exact comparison:
    /// any change, however small, is kept.)
    fn is_pristine_over(&self, z0: f64) -> bool {
        self.z_ref == z0
            && self.z_p == 0.0
            && self.sigma_y == 0.0
            && self.loose == 0.0
            && self.loose_sink == 0.0
            && self.shear == [0.0; 3]
            && !self.in_contact
            && self.stamp == 0
    }
}

/// Allocation counters of a grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GridStats {
    /// Tiles holding touched nodes now.
    pub tiles_in_use: usize,
    /// Tiles ever taken from the heap (the pool only grows).
    pub tiles_allocated: u64,
    /// Tile allocations served from the pool after a reset.
    pub tiles_reused: u64,
    /// Bytes held by tiles (in use and pooled) and the tile index.
    pub allocated_bytes: usize,
}

type TileKey = (i64, i64);

/// One pooled tile: its tile coordinates and its nodes, row-major (local j, then local i).
#[derive(Clone)]
struct Slot {
    key: TileKey,
    nodes: Box<[Node]>,
}

/// A read-only view of one touched tile, for output (VTK, rut profiles).
#[derive(Debug, Clone, Copy)]
pub struct TileView<'a> {
    /// Node index of the tile's first node (i0, j0).
    pub origin: (i64, i64),
    /// [`TILE_SIZE`]² nodes, row-major: `nodes[lj * TILE_SIZE + li]` is node (i0 + li, j0 + lj).
    pub nodes: &'a [Node],
}

/// The sparse soil height grid over a base shape. Part of a simulation's mutable state; one
/// per evaluation (it is `Send + Sync`; mutation needs `&mut`).
#[derive(Clone)]
pub struct SoilGrid {
    spacing: f64,
    base: BaseShape,
    /// Base frame in world: columns are x̂_b, ŷ_b, ẑ_b in world coordinates.
    rot_wb: Rotation3<f64>,
    index: HashMap<TileKey, u32, FxBuildHasher>,
    /// slots[..active] are in use, in allocation order; slots[active..] are pooled.
    slots: Vec<Slot>,
    active: usize,
    /// The last tile found by a mutating accessor.
    last: Option<(TileKey, usize)>,
    tiles_allocated: u64,
    tiles_reused: u64,
}

impl fmt::Debug for SoilGrid {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SoilGrid")
            .field("spacing", &self.spacing)
            .field("base", &self.base)
            .field("stats", &self.stats())
            .finish()
    }
}

impl SoilGrid {
    /// A grid of spacing `spacing` (m; finite, > 0; typically 0.005–0.02 for a rover wheel)
    /// over `base`. A plane's slope must lie in (−90°, 90°).
    pub fn new(spacing: f64, base: BaseShape) -> Result<Self, Error> {
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(Error::Invalid(format!(
                "grid spacing {spacing} m must be a finite positive length"
            )));
        }
        let rot_wb = match base {
            BaseShape::Plane { slope } => {
                if !(slope.is_finite() && slope.abs() < std::f64::consts::FRAC_PI_2) {
                    return Err(Error::Invalid(format!(
                        "base slope {}° is outside the valid range (-90, 90)",
                        slope.to_degrees()
                    )));
                }
                Rotation3::from_axis_angle(&Vector3::y_axis(), -slope)
            }
            BaseShape::Flat | BaseShape::Dem(_) => Rotation3::identity(),
        };
        Ok(Self {
            spacing,
            base,
            rot_wb,
            index: HashMap::default(),
            slots: Vec::new(),
            active: 0,
            last: None,
            tiles_allocated: 0,
            tiles_reused: 0,
        })
    }

    /// Grid spacing h (m).
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// The base shape.
    pub fn base(&self) -> &BaseShape {
        &self.base
    }

    /// Rotation of the base frame in the world (columns: base axes in world coordinates).
    pub fn rot_wb(&self) -> &Rotation3<f64> {
        &self.rot_wb
    }

    /// The base normal ẑ_b in world coordinates.
    pub fn base_normal_w(&self) -> Vector3<f64> {
        self.rot_wb * Vector3::z()
    }

    /// A world point in base coordinates.
    pub fn world_to_base(&self, p_w: &Point3<f64>) -> Point3<f64> {
        self.rot_wb.inverse_transform_point(p_w)
    }

    /// A base point in world coordinates.
    pub fn base_to_world(&self, p_b: &Point3<f64>) -> Point3<f64> {
        self.rot_wb * p_b
    }

    /// A world vector (velocity, force, shear) in base coordinates.
    pub fn world_to_base_vector(&self, v_w: &Vector3<f64>) -> Vector3<f64> {
        self.rot_wb.inverse_transform_vector(v_w)
    }

    /// A base vector in world coordinates.
    pub fn base_to_world_vector(&self, v_b: &Vector3<f64>) -> Vector3<f64> {
        self.rot_wb * v_b
    }

    /// The node at the lower-left corner of the grid cell holding base point (x, y).
    pub fn cell_of(&self, x_b: f64, y_b: f64) -> (i64, i64) {
        (
            (x_b / self.spacing).floor() as i64,
            (y_b / self.spacing).floor() as i64,
        )
    }

    /// The node nearest to base point (x, y).
    pub fn nearest_node(&self, x_b: f64, y_b: f64) -> (i64, i64) {
        (
            (x_b / self.spacing).round() as i64,
            (y_b / self.spacing).round() as i64,
        )
    }

    /// Base coordinates (x, y) of node (i, j).
    pub fn node_xy(&self, i: i64, j: i64) -> (f64, f64) {
        (i as f64 * self.spacing, j as f64 * self.spacing)
    }

    /// Base elevation z0 (m) at node (i, j), from the base shape.
    pub fn z0(&self, i: i64, j: i64) -> f64 {
        base_z0(&self.base, self.spacing, i, j)
    }

    /// The state of node (i, j), pristine if untouched. Allocates nothing.
    pub fn node(&self, i: i64, j: i64) -> Node {
        self.stored(i, j)
            .copied()
            .unwrap_or_else(|| Node::pristine(self.z0(i, j)))
    }

    /// The stored state of node (i, j), `None` if its tile was never touched.
    pub fn stored(&self, i: i64, j: i64) -> Option<&Node> {
        let (key, local) = split(i, j);
        let slot = *self.index.get(&key)? as usize;
        Some(&self.slots[slot].nodes[local])
    }

    /// Node (i, j) for writing; allocates its tile (pristine) on first touch.
    pub fn node_mut(&mut self, i: i64, j: i64) -> &mut Node {
        let (key, local) = split(i, j);
        let slot = match self.find_cached(key) {
            Some(slot) => slot,
            None => self.allocate(key),
        };
        &mut self.slots[slot].nodes[local]
    }

    /// How many of `len` nodes from column `i` along a row lie in `i`'s tile (at least 1
    /// for `len` ≥ 1): the longest run [`SoilGrid::segment_mut`] takes.
    pub fn segment_len(i: i64, len: usize) -> usize {
        (TILE_SIZE - (i & TILE_MASK) as usize).min(len)
    }

    /// Nodes (i..i + len, j) for writing, which must lie in one tile (`len` at most
    /// [`SoilGrid::segment_len`]); allocates the tile (pristine) on first touch, as
    /// [`SoilGrid::node_mut`] of any of them would.
    pub fn segment_mut(&mut self, i: i64, j: i64, len: usize) -> &mut [Node] {
        let (key, local) = split(i, j);
        let slot = match self.find_cached(key) {
            Some(slot) => slot,
            None => self.allocate(key),
        };
        &mut self.slots[slot].nodes[local..local + len]
    }

    /// Copy the rectangle of `ni` × `nj` nodes starting at (i0, j0) into `out`, dense and
    /// row-major (`out[(j − j0) · ni + (i − i0)]`), pristine where untouched. Allocates no
    /// tiles, and no memory when `out` already has the capacity.
    pub fn read_window(&self, i0: i64, j0: i64, ni: usize, nj: usize, out: &mut Vec<Node>) {
        out.clear();
        out.reserve(ni * nj);
        for dj in 0..nj as i64 {
            let j = j0 + dj;
            let mut i = i0;
            let i_end = i0 + ni as i64;
            while i < i_end {
                let ((ti, tj), local) = split(i, j);
                let len = ((TILE_SIZE - (i & TILE_MASK) as usize) as i64).min(i_end - i);
                match self.index.get(&(ti, tj)) {
                    Some(&slot) => out.extend_from_slice(
                        &self.slots[slot as usize].nodes[local..local + len as usize],
                    ),
                    None => out.extend((i..i + len).map(|ii| Node::pristine(self.z0(ii, j)))),
                }
                i += len;
            }
        }
    }

    /// Commit the rectangle of `ni` × `nj` nodes at (i0, j0), laid out as
    /// [`SoilGrid::read_window`] returns it. A tile is allocated only where one of its nodes
    /// differs from pristine; `z0` of the given nodes is ignored (z0 never changes).
    ///
    /// Panics if `nodes.len() != ni * nj` (a caller bug, not an input error).
    pub fn write_window(&mut self, i0: i64, j0: i64, ni: usize, nj: usize, nodes: &[Node]) {
        assert_eq!(
            nodes.len(),
            ni * nj,
            "write_window: {} nodes for a {ni} × {nj} window",
            nodes.len()
        );
        self.write_kept(i0, j0, ni, nj, nodes, |_| true);
    }

    /// [`SoilGrid::write_window`] of the nodes marked by `bit` in `marks` (laid out as
    /// `nodes`) alone, for a window whose other nodes hold what the grid holds (pristine
    /// where untouched, as [`SoilGrid::read_window`] gives them): the same nodes stored and the
    /// same tiles allocated, in the same order (a tile only for a segment with a marked node
    /// that differs from pristine, the segment's other nodes being pristine).
    ///
    /// Panics if `nodes` or `marks` does not hold `ni * nj` entries.
    #[allow(clippy::too_many_arguments)]
    pub fn write_window_marked(
        &mut self,
        i0: i64,
        j0: i64,
        ni: usize,
        nj: usize,
        nodes: &[Node],
        marks: &[u8],
        bit: u8,
    ) {
        assert!(
            nodes.len() == ni * nj && marks.len() == ni * nj,
            "write_window_marked: {} nodes, {} marks for a {ni} × {nj} window",
            nodes.len(),
            marks.len()
        );
        self.write_kept(i0, j0, ni, nj, nodes, |q| marks[q] & bit != 0);
    }

    /// Store the window nodes (row-major, `ni` per row) whose index `keep` accepts, tile
    /// segment by tile segment: a segment with no kept node is skipped, and a tile is
    /// allocated only for a segment with a kept node that differs from pristine.
    fn write_kept(
        &mut self,
        i0: i64,
        j0: i64,
        ni: usize,
        nj: usize,
        nodes: &[Node],
        keep: impl Fn(usize) -> bool,
    ) {
        for (dj, row) in nodes.chunks_exact(ni.max(1)).take(nj).enumerate() {
            let j = j0 + dj as i64;
            let mut k = 0usize;
            while k < ni {
                let i = i0 + k as i64;
                let (key, local) = split(i, j);
                let len = (TILE_SIZE - (i & TILE_MASK) as usize).min(ni - k);
                let seg = &row[k..k + len];
                let q0 = dj * ni + k;
                k += len;
                if !(0..len).any(|m| keep(q0 + m)) {
                    continue;
                }
                let slot = match self.find_cached(key) {
                    Some(slot) => Some(slot),
                    None => {
                        let touched = seg.iter().enumerate().any(|(m, n)| {
                            keep(q0 + m)
                                && !n.is_pristine_over(base_z0(
                                    &self.base,
                                    self.spacing,
                                    i + m as i64,
                                    j,
                                ))
                        });
                        touched.then(|| self.allocate(key))
                    }
                };
                if let Some(slot) = slot {
                    let dst = &mut self.slots[slot].nodes[local..local + len];
                    for (m, (d, s)) in dst.iter_mut().zip(seg).enumerate() {
                        if keep(q0 + m) {
                            *d = Node { z0: d.z0, ..*s };
                        }
                    }
                }
            }
        }
    }

    /// Number of tiles holding touched nodes.
    pub fn touched_tiles(&self) -> usize {
        self.active
    }

    /// Bytes held by the tiles (in use and pooled) and the tile index.
    pub fn allocated_bytes(&self) -> usize {
        let tile = TILE_NODES * std::mem::size_of::<Node>();
        let slot = std::mem::size_of::<Slot>();
        let entry = std::mem::size_of::<(TileKey, u32)>() + 1;
        self.slots.len() * tile + self.slots.capacity() * slot + self.index.capacity() * entry
    }

    /// Allocation counters.
    pub fn stats(&self) -> GridStats {
        GridStats {
            tiles_in_use: self.active,
            tiles_allocated: self.tiles_allocated,
            tiles_reused: self.tiles_reused,
            allocated_bytes: self.allocated_bytes(),
        }
    }

    /// Forget every touched node; the tiles go back to the pool for reuse.
    pub fn reset(&mut self) {
        self.index.clear();
        self.active = 0;
        self.last = None;
    }

    /// The touched tiles, in allocation order (deterministic for a given run).
    pub fn tiles(&self) -> impl Iterator<Item = TileView<'_>> + '_ {
        self.slots[..self.active].iter().map(|s| TileView {
            origin: (s.key.0 << TILE_SHIFT, s.key.1 << TILE_SHIFT),
            nodes: &s.nodes,
        })
    }

    /// The slot of a tile, through the last-tile cache.
    fn find_cached(&mut self, key: TileKey) -> Option<usize> {
        if let Some((k, slot)) = self.last
            && k == key
        {
            return Some(slot);
        }
        let slot = *self.index.get(&key)? as usize;
        self.last = Some((key, slot));
        Some(slot)
    }

    /// Take a tile from the pool (or the heap), fill it pristine, index it.
    fn allocate(&mut self, key: TileKey) -> usize {
        let slot = self.active;
        if slot < self.slots.len() {
            self.tiles_reused += 1;
            self.slots[slot].key = key;
        } else {
            self.tiles_allocated += 1;
            self.slots.push(Slot {
                key,
                nodes: vec![Node::pristine(0.0); TILE_NODES].into_boxed_slice(),
            });
        }
        let (i0, j0) = (key.0 << TILE_SHIFT, key.1 << TILE_SHIFT);
        let (base, h) = (&self.base, self.spacing);
        for (k, node) in self.slots[slot].nodes.iter_mut().enumerate() {
            let (li, lj) = ((k % TILE_SIZE) as i64, (k / TILE_SIZE) as i64);
            *node = Node::pristine(base_z0(base, h, i0 + li, j0 + lj));
        }
        self.active += 1;
        self.index.insert(key, slot as u32);
        self.last = Some((key, slot));
        slot
    }
}

fn base_z0(base: &BaseShape, h: f64, i: i64, j: i64) -> f64 {
    base.elevation(i as f64 * h, j as f64 * h)
}

/// Tile coordinates and the node's index inside its tile (floor division for negatives).
fn split(i: i64, j: i64) -> (TileKey, usize) {
    let key = (i >> TILE_SHIFT, j >> TILE_SHIFT);
    let local = (j & TILE_MASK) as usize * TILE_SIZE + (i & TILE_MASK) as usize;
    (key, local)
}

/// An Fx-style hasher (the rustc hasher's mixing step: rotate, xor, multiply): fast for the
/// small integer keys of tile coordinates. Deterministic (no random seed). Not DoS-resistant,
/// which does not matter for keys the program makes itself.
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct FxHasher {
    hash: u64,
}

const FX_SEED: u64 = 0x51_7c_c1_b7_27_22_0a_95;

impl FxHasher {
    #[inline]
    fn add(&mut self, word: u64) {
        self.hash = (self.hash.rotate_left(5) ^ word).wrapping_mul(FX_SEED);
    }
}

impl Hasher for FxHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.add(u64::from_le_bytes(word));
        }
    }
    #[inline]
    fn write_u64(&mut self, i: u64) {
        self.add(i);
    }
    #[inline]
    fn write_i64(&mut self, i: i64) {
        self.add(i as u64);
    }
    #[inline]
    fn write_u32(&mut self, i: u32) {
        self.add(u64::from(i));
    }
    #[inline]
    fn write_usize(&mut self, i: usize) {
        self.add(i as u64);
    }
    #[inline]
    fn finish(&self) -> u64 {
        self.hash
    }
}

/// `HashMap<K, V, FxBuildHasher>`: a map keyed by small integers.
pub(crate) type FxBuildHasher = BuildHasherDefault<FxHasher>;

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(h: f64) -> SoilGrid {
        SoilGrid::new(h, BaseShape::Flat).expect("valid grid")
    }

    #[test]
    fn negative_indices_map_to_their_own_tiles() {
        assert_eq!(split(-1, -1), ((-1, -1), TILE_NODES - 1));
        assert_eq!(split(-32, 0), ((-1, 0), 0));
        assert_eq!(split(31, 32), ((0, 1), 31));
    }

    #[test]
    fn node_mut_allocates_one_tile_and_the_rest_stays_pristine() {
        let mut g = flat(0.01);
        g.node_mut(-5, 7).z_p = 0.02;
        assert_eq!(g.touched_tiles(), 1);
        assert_eq!(g.node(-5, 7).z_p, 0.02);
        assert_eq!(g.node(-4, 7), Node::pristine(0.0));
        assert!(g.stored(100, 100).is_none());
    }

    #[test]
    fn reset_returns_tiles_to_the_pool() {
        let mut g = flat(0.01);
        g.node_mut(0, 0).z_p = 1.0;
        g.node_mut(1000, 0).z_p = 1.0;
        g.reset();
        assert_eq!(g.touched_tiles(), 0);
        assert_eq!(g.node(0, 0), Node::pristine(0.0));
        g.node_mut(-3000, 5).z_ref = 0.5;
        let s = g.stats();
        assert_eq!(
            (s.tiles_in_use, s.tiles_allocated, s.tiles_reused),
            (1, 2, 1)
        );
        // a reused tile is pristine apart from what was written
        assert_eq!(g.node(-2999, 5), Node::pristine(0.0));
    }

    #[test]
    fn write_window_marked_stores_what_write_window_stores() {
        // a window over one existing tile and untouched ones; some nodes changed and marked,
        // one marked node changed back to pristine (its segment allocates nothing)
        let (i0, j0, ni, nj) = (-40, -3, 80, 5);
        let mut a = flat(0.01);
        a.node_mut(5, 0).z_p = 0.01;
        let mut b = a.clone();
        let mut nodes = Vec::new();
        a.read_window(i0, j0, ni, nj, &mut nodes);
        let mut marks = vec![0u8; nodes.len()];
        for &(k, dz) in &[
            (3usize, 0.002),
            (45, -0.001),
            (2 * 80 + 70, 0.004),
            (300, 0.0),
        ] {
            nodes[k].z_ref += dz;
            marks[k] = 4;
        }
        a.write_window(i0, j0, ni, nj, &nodes);
        b.write_window_marked(i0, j0, ni, nj, &nodes, &marks, 4);
        let keys = |g: &SoilGrid| g.tiles().map(|t| t.origin).collect::<Vec<_>>();
        assert_eq!(keys(&a), keys(&b));
        for (ta, tb) in a.tiles().zip(b.tiles()) {
            assert_eq!(ta.nodes, tb.nodes);
        }
    }

    #[test]
    fn fx_hash_spreads_neighbouring_tiles() {
        use std::hash::BuildHasher;
        let b = FxBuildHasher::default();
        let h = |k: TileKey| b.hash_one(k);
        assert_ne!(h((0, 1)), h((1, 0)));
        assert_ne!(h((0, 0)), h((0, 1)));
    }

    #[test]
    fn grid_rejects_bad_spacing_and_slope() {
        assert!(SoilGrid::new(0.0, BaseShape::Flat).is_err());
        assert!(SoilGrid::new(f64::NAN, BaseShape::Flat).is_err());
        assert!(SoilGrid::new(0.01, BaseShape::Plane { slope: 1.6 }).is_err());
    }
}
