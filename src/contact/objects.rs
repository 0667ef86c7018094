//! Contact objects: the surfaces that can touch the terrain — generated wheel meshes, the
//! bed plate, and links' URDF collision shapes — each a closed mesh in its own frame, posed
//! on a body. Built once per simulation from the model and the fidelity (immutable after).

use std::path::Path;

use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};

use crate::design::wheel_mesh::{
    GrouserForm, GrouserGeometry, WheelGeometry, WheelSurface, default_resolution, generate,
};
use crate::design::{Geometry, PlateShape, spec::GrouserShape};
use crate::error::Error;
use crate::geometry::{Bvh, TriMesh, io, primitives};
use crate::model::Model;

/// What a contact object is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObjectKind {
    /// Wheel `k` of the model.
    Wheel(usize),
    /// The test-bed plate.
    Plate,
    /// Collision shape `k` of the model (chassis belly, bogies).
    Shape(usize),
}

/// One contact surface.
#[derive(Debug, Clone)]
pub struct ContactObject {
    pub name: String,
    pub kind: ObjectKind,
    pub body: usize,
    /// Object frame in the body frame.
    pub pose_bo: Isometry3<f64>,
    /// Closed, outward-oriented surface in the object frame.
    pub mesh: TriMesh,
    /// Outward unit normal of each triangle (object frame).
    pub normals: Vec<Vector3<f64>>,
    /// The generated wheel surface (segment ids, grouser tags), for wheels.
    pub wheel: Option<WheelSurface>,
    /// The segmented flexible rim (DESIGN.md §8), for flexible wheels.
    pub flex: Option<FlexRim>,
    /// The grouser-tip cylinder of a grousered wheel: soil inside it is trapped between
    /// grousers and sheared at the tip radius (SCM).
    pub envelope: Option<Envelope>,
    /// A grousered wheel built as the cylinder through its grouser tips, because the soil
    /// grid does not resolve the grousers ([`ObjectOptions::grid_spacing`]): its surface
    /// shears on soil (the SCM takes the soil's c and φ, not the rim interface's).
    pub homogenised: bool,
    /// Radius of a sphere about the object origin holding the mesh (broad phase).
    pub bounding_radius: f64,
    /// AABB tree of the mesh (object frame).
    pub bvh: Bvh,
}

impl ContactObject {
    fn new(
        name: String,
        kind: ObjectKind,
        body: usize,
        pose_bo: Isometry3<f64>,
        mesh: TriMesh,
    ) -> Self {
        let normals = (0..mesh.triangles.len() as u32)
            .map(|t| mesh.triangle_normal(t))
            .collect();
        let bounding_radius = mesh
            .vertices
            .iter()
            .map(|v| v.coords.norm())
            .fold(0.0, f64::max);
        let bvh = Bvh::build(&mesh);
        Self {
            name,
            kind,
            body,
            pose_bo,
            mesh,
            normals,
            wheel: None,
            flex: None,
            envelope: None,
            homogenised: false,
            bounding_radius,
            bvh,
        }
    }
}

/// The cylinder through a grousered wheel's grouser tips (object frame: axis y, centred at
/// the origin).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Envelope {
    /// Grouser-tip radius (m).
    pub radius: f64,
    /// Half the rim width (m).
    pub half_width: f64,
    /// Grouser thickness (m): the soil between grousers is modelled only on a grid that
    /// resolves it.
    pub thickness: f64,
    /// Grouser height (m): the tip radius less the rim radius.
    pub height: f64,
    /// Number of grousers; grouser k's centre line lies at the wheel angle
    /// θ = atan2(x, −z) = phase + 2π k / count + chevron |y| (rad; chevron = tan(arm) / r,
    /// 0 for straight grousers).
    pub count: u32,
    pub phase: f64,
    pub chevron: f64,
}

/// Whether an SCM grid of spacing `h` resolves grousers `thickness` thick (h ≤ thickness,
/// with room for round-off): then the grousers are geometry and the soil between them is
/// modelled; on a coarser grid the wheel is the cylinder through their tips.
pub fn grid_resolves_grousers(h: f64, thickness: f64) -> bool {
    h <= thickness * (1.0 + 1e-9)
}

impl Envelope {
    /// Whether a grid of spacing `h` resolves these grousers ([`grid_resolves_grousers`]).
    pub fn resolved_by(&self, h: f64) -> bool {
        grid_resolves_grousers(h, self.thickness)
    }

    /// Where the line p + t d (object frame) enters and leaves the cylinder: (t_in, t_out,
    /// the entry point), or None when it misses the cylinder or its entry lies beyond the
    /// rim's edges.
    pub fn crossing(&self, p: &Point3<f64>, d: &Vector3<f64>) -> Option<(f64, f64, Point3<f64>)> {
        let a = d.x * d.x + d.z * d.z;
        if a < 1e-12 {
            return None;
        }
        let b = 2.0 * (p.x * d.x + p.z * d.z);
        let c = p.x * p.x + p.z * p.z - self.radius * self.radius;
        let disc = b * b - 4.0 * a * c;
        if disc <= 0.0 {
            return None;
        }
        let sq = disc.sqrt();
        let (t0, t1) = ((-b - sq) / (2.0 * a), (-b + sq) / (2.0 * a));
        let x = p + d * t0;
        (x.y.abs() <= self.half_width).then_some((t0, t1, x))
    }

    /// The gap holding object-frame point `p`: gap k lies between grousers k and k + 1.
    pub fn gap(&self, p: &Point3<f64>) -> usize {
        let count = self.count.max(1) as usize;
        let pitch = std::f64::consts::TAU / count as f64;
        let theta = p.x.atan2(-p.z) - self.phase - self.chevron * p.y.abs();
        ((theta.rem_euclid(std::f64::consts::TAU) / pitch) as usize).min(count - 1)
    }
}

/// A segmented flexible rim (DESIGN.md §8): S segments around the wheel, each a radial
/// spring–damper carrying the contact pressure on its own facets. A segment's deflection
/// moves its vertices radially inward (the mesh's vertex segment ids); contact models solve
/// each segment's equilibrium every step (bounded root finding, never a lagged update).
#[derive(Debug, Clone)]
pub struct FlexRim {
    pub segments: usize,
    /// Segment of each triangle (by its centroid's wheel angle θ = atan2(x, −z)).
    pub triangle_segment: Vec<u16>,
    /// Radial stiffness of one segment (N/m): radial_stiffness × arc length 2π r / S.
    pub k_segment: f64,
    /// Radial damping of one segment (N·s/m).
    pub c_segment: f64,
    /// Deflection at which the rim bottoms out on the hub (m).
    pub max_deflection: f64,
    /// Unloaded rim radius (m).
    pub radius: f64,
    /// Wheel angle of each segment's centre (rad, θ = 0 at the bottom).
    pub segment_angle: Vec<f64>,
}

impl FlexRim {
    /// The rim of `surface`; the segments' stiffness and damping are per arc length of the
    /// rim radius `rim_radius` (the surface's, or the rim under a grouser envelope).
    pub fn new(surface: &WheelSurface, f: &crate::design::FlexibleRim, rim_radius: f64) -> Self {
        let s = f.segments.max(1) as usize;
        let tau = std::f64::consts::TAU;
        let arc = tau * rim_radius / s as f64;
        let triangle_segment = surface
            .mesh
            .triangles
            .iter()
            .map(|t| {
                let c = t
                    .iter()
                    .map(|&v| surface.mesh.vertices[v as usize].coords)
                    .sum::<Vector3<f64>>()
                    / 3.0;
                let theta = c.x.atan2(-c.z).rem_euclid(tau);
                ((theta / (tau / s as f64)) as usize).min(s - 1) as u16
            })
            .collect();
        Self {
            segments: s,
            triangle_segment,
            k_segment: f.radial_stiffness * arc,
            c_segment: f.damping * arc,
            max_deflection: f.max_deflection,
            radius: surface.rim_radius,
            segment_angle: (0..s).map(|k| (k as f64 + 0.5) * tau / s as f64).collect(),
        }
    }

    /// A segment out of contact springing back through its damper over one step.
    pub fn relaxed(&self, delta: f64, dt: f64) -> f64 {
        let c = if dt > 0.0 { self.c_segment / dt } else { 0.0 };
        (delta * c / (self.k_segment + c)).max(0.0)
    }

    /// A rim vertex (object frame, axle along y) moved radially inward by `delta`.
    #[inline]
    pub fn deflected(v: &Point3<f64>, delta: f64) -> Point3<f64> {
        v - radial(v) * delta
    }

    /// The segment equilibrium k δ + c (δ − δ_prev)/dt = F(δ) on [0, δ_max], F decreasing in
    /// δ (the contact unloads as the rim gives): Illinois regula falsi on a bracket, so the
    /// answer is bounded and unique — no step-to-step flip-flop. Returns (δ, bottomed out).
    /// `force` may keep per-node scratch between its calls (hence `FnMut`); it must return
    /// the same value for the same δ.
    pub fn solve_segment(&self, prev: f64, dt: f64, force: impl FnMut(f64) -> f64) -> (f64, bool) {
        self.solve_segment_near(prev, dt, prev, 0.02 * self.max_deflection, force)
    }

    /// [`Self::solve_segment`] with the first bracket [`near` − `span`, `near` + `span`]
    /// (within [0, δ_max]) in place of the last deflection's ± 2 % of δ_max: a caller that
    /// knows the root closely (a continuous rim's later sweeps) saves iterations. The answer
    /// is the same root to the solver's tolerance; a bracket that misses falls back to the
    /// whole range.
    pub fn solve_segment_near(
        &self,
        prev: f64,
        dt: f64,
        near: f64,
        span: f64,
        mut force: impl FnMut(f64) -> f64,
    ) -> (f64, bool) {
        let c = if dt > 0.0 { self.c_segment / dt } else { 0.0 };
        let mut f = |d: f64| self.k_segment * d + c * (d - prev) - force(d);
        // bracket near the expected deflection first, the whole range [0, δ_max] when that
        // does not bracket the root
        let (mut a, mut b) = (0.0, self.max_deflection);
        let (mut fa, mut fb);
        let (la, lb) = (
            (near - span).max(0.0),
            (near + span).min(self.max_deflection),
        );
        let (fla, flb) = (f(la), f(lb));
        if fla < 0.0 && flb > 0.0 {
            a = la;
            b = lb;
            fa = fla;
            fb = flb;
        } else {
            fa = if la == 0.0 { fla } else { f(a) };
            fb = if lb == self.max_deflection { flb } else { f(b) };
            if fa >= 0.0 {
                return (0.0, false);
            }
            if fb <= 0.0 {
                return (b, true);
            }
            if fla < 0.0 {
                a = la;
                fa = fla;
            }
            if flb > 0.0 {
                b = lb;
                fb = flb;
            }
        }
        let mut side = 0;
        for _ in 0..60 {
            let x = (a * fb - b * fa) / (fb - fa);
            let fx = f(x);
            if fx.abs() <= 1e-7 * self.k_segment * self.max_deflection || (b - a) < 1e-10 {
                return (x, false);
            }
            if fx < 0.0 {
                a = x;
                fa = fx;
                if side == -1 {
                    fb *= 0.5;
                }
                side = -1;
            } else {
                b = x;
                fb = fx;
                if side == 1 {
                    fa *= 0.5;
                }
                side = 1;
            }
        }
        (0.5 * (a + b), false)
    }
}

/// The outward radial unit vector of a point in a wheel's frame (axle along y); zero on the
/// axle.
#[inline]
pub fn radial(v: &Point3<f64>) -> Vector3<f64> {
    let r = (v.x * v.x + v.z * v.z).sqrt();
    if r > 0.0 {
        Vector3::new(v.x / r, 0.0, v.z / r)
    } else {
        Vector3::zeros()
    }
}

/// The wheel geometry the mesh generator takes, from the design's wheel parameters.
pub fn wheel_geometry(params: &crate::design::WheelParams) -> WheelGeometry {
    WheelGeometry {
        radius: params.radius,
        width: params.width,
        grousers: params.grousers.map(|g| GrouserGeometry {
            count: g.count,
            height: g.height,
            thickness: g.thickness,
            form: match g.shape {
                GrouserShape::Straight => GrouserForm::Straight,
                GrouserShape::Chevron => GrouserForm::Chevron {
                    arm_angle_rad: g.chevron_angle,
                },
            },
        }),
        segments: params.flexible.map_or(1, |f| f.segments),
    }
}

/// Generate a wheel surface at a vertex spacing (None: the generator's default).
pub fn wheel_surface(
    params: &crate::design::WheelParams,
    vertex_spacing: Option<f64>,
) -> Result<WheelSurface, Error> {
    wheel_surface_with(params, vertex_spacing, None)
}

/// [`wheel_surface`] with the number of width divisions fixed (ruled rims only; a chevron
/// keeps what its twist needs).
pub fn wheel_surface_with(
    params: &crate::design::WheelParams,
    vertex_spacing: Option<f64>,
    width_divisions: Option<u32>,
) -> Result<WheelSurface, Error> {
    let geom = wheel_geometry(params);
    let mut res = default_resolution(&geom);
    if let Some(s) = vertex_spacing {
        res.vertex_spacing = s.min(res.vertex_spacing);
    }
    let nominal = res.vertex_spacing;
    // a flexible rim's segments are rigid arcs: at least six facets each, so the chords'
    // sag stays well below the segment deflections (contact length within about 2 % of the
    // segment model against about 5 % at three facets)
    if let Some(f) = params.flexible {
        let arc = std::f64::consts::TAU * params.radius / f.segments.max(1) as f64;
        res.vertex_spacing = res.vertex_spacing.min(arc / 6.0);
    }
    // a straight-grousered or plain rim is a ruled surface across the width, so the width
    // divisions only set the friction-element resolution (scrub torque): 4–8 elements
    if !matches!(
        geom.grousers.map(|g| g.form),
        Some(GrouserForm::Chevron { .. })
    ) {
        res.width_divisions = width_divisions
            .unwrap_or(((params.width / (2.0 * nominal)).ceil() as u32).clamp(4, 16));
    }
    generate(&geom, &res).map_err(|e| Error::Invalid(format!("wheel mesh: {e}")))
}

/// Options for building contact objects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectOptions {
    /// Wheel-mesh vertex spacing (m); None: the generator's default.
    pub vertex_spacing: Option<f64>,
    /// Include URDF collision shapes of non-wheel links (belly contact).
    pub collision_shapes: bool,
    /// Plate dimensions overriding the design's.
    pub plate: Option<PlateShape>,
    /// Width divisions of ruled wheel rims. On soil alone one division is exact (the SCM casts
    /// rays, and a ruled rim needs no cross-sections); hard contact wants 4–8 friction
    /// elements across the width (None).
    pub width_divisions: Option<u32>,
    /// Spacing of the soil grid (m), None without soil. A wheel whose grousers are thinner
    /// than it is built as the cylinder through the grouser tips (`homogenised`): on such a
    /// grid a grouser is hit only where it happens to cross a node, so it flickers in and out
    /// of contact, and the grid cannot hold the soil between grousers either; that soil
    /// moves with the wheel, so the wheel shears soil on soil at the tip radius.
    pub grid_spacing: Option<f64>,
}

/// Build every contact object of a model. `base_dir` resolves URDF mesh file names.
pub fn build_objects(
    model: &Model,
    options: &ObjectOptions,
    base_dir: &Path,
) -> Result<Vec<ContactObject>, Error> {
    let mut out = Vec::new();
    for (k, w) in model.wheels.iter().enumerate() {
        let unresolved = |g: &crate::design::Grousers| {
            options
                .grid_spacing
                .is_some_and(|h| !grid_resolves_grousers(h, g.thickness))
        };
        let homogenised = w.params.grousers.as_ref().filter(|g| unresolved(g));
        let params = match homogenised {
            Some(g) => crate::design::WheelParams {
                radius: w.params.radius + g.height,
                grousers: None,
                ..w.params
            },
            None => w.params,
        };
        let surface = wheel_surface_with(&params, options.vertex_spacing, options.width_divisions)?;
        let mut obj = ContactObject::new(
            w.name.clone(),
            ObjectKind::Wheel(k),
            w.body,
            w.pose_bw,
            surface.mesh.clone(),
        );
        if let Some(f) = w.params.flexible {
            obj.flex = Some(FlexRim::new(&surface, &f, w.params.radius));
        }
        obj.homogenised = homogenised.is_some();
        if let Some(g) = w.params.grousers.filter(|_| !obj.homogenised) {
            obj.envelope = Some(Envelope {
                radius: w.params.radius + g.height,
                half_width: 0.5 * w.params.width,
                thickness: g.thickness,
                height: g.height,
                count: g.count,
                phase: surface.grouser_phase,
                chevron: match g.shape {
                    GrouserShape::Chevron => g.chevron_angle.tan() / w.params.radius,
                    GrouserShape::Straight => 0.0,
                },
            });
        }
        obj.wheel = Some(surface);
        out.push(obj);
    }
    if let Some(p) = &model.plate {
        let shape = options.plate.unwrap_or(p.shape);
        let mesh = plate_mesh(&shape, p.thickness, options.vertex_spacing);
        out.push(ContactObject::new(
            "plate".into(),
            ObjectKind::Plate,
            p.body,
            p.pose_bp,
            mesh,
        ));
    }
    if options.collision_shapes {
        for (k, c) in model.collisions.iter().enumerate() {
            let mesh = shape_mesh(&c.geometry, base_dir)?;
            out.push(ContactObject::new(
                format!("{}#{k}", c.link),
                ObjectKind::Shape(k),
                c.body,
                c.pose_bc,
                mesh,
            ));
        }
    }
    Ok(out)
}

/// A plate with its bottom face at z = 0 of its frame.
pub fn plate_mesh(shape: &PlateShape, thickness: f64, spacing: Option<f64>) -> TriMesh {
    match *shape {
        PlateShape::Circle { radius } => {
            let s = spacing.unwrap_or(radius / 40.0).min(radius / 20.0);
            let segments = ((std::f64::consts::TAU * radius / s).ceil() as u32).clamp(64, 4096);
            // the primitive cylinder's axis is y: turn it to z and lift its bottom to z = 0
            let rot =
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
            primitives::cylinder(radius, thickness, segments).transformed(&Isometry3::from_parts(
                Vector3::new(0.0, 0.0, thickness / 2.0).into(),
                rot,
            ))
        }
        PlateShape::Rectangle { length, width } => {
            primitives::cuboid(Vector3::new(length / 2.0, width / 2.0, thickness / 2.0))
                .transformed(&Isometry3::translation(0.0, 0.0, thickness / 2.0))
        }
    }
}

/// A URDF collision geometry as a mesh in its collision frame.
pub fn shape_mesh(geometry: &Geometry, base_dir: &Path) -> Result<TriMesh, Error> {
    Ok(match geometry {
        Geometry::Box { size } => primitives::cuboid(size / 2.0),
        Geometry::Cylinder { radius, length } => {
            // URDF cylinders are along z; the primitive is along y
            let rot =
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
            primitives::cylinder(*radius, *length, 64)
                .transformed(&Isometry3::from_parts(Default::default(), rot))
        }
        Geometry::Sphere { radius } => primitives::icosphere(*radius, 3),
        Geometry::Mesh { filename, scale } => {
            let name = filename.trim_start_matches("file://");
            let path = base_dir.join(name);
            let mut m = io::load_mesh(&path)?;
            for v in &mut m.vertices {
                *v = Point3::new(v.x * scale.x, v.y * scale.y, v.z * scale.z);
            }
            m
        }
    })
}
