//! Polygonal Contact Model against closed forms: a rigid cylinder and a sphere pressed into
//! an elastic layer, a flat box's uniform pressure, the AABB-tree contact set against brute
//! force, static friction and sliding on an incline, a bouncing sphere's energy, and the
//! free-carriage wheel climbing a step.

use std::f64::consts::PI;

use nalgebra::{Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;

use regolith::contact::anchors::AnchorLaw;
use regolith::contact::ground::{Plane, PlaneContact};
use regolith::contact::pcm::sources::RockPlacement;
use regolith::contact::pcm::{BroadPhase, Material, PcmOptions, PcmTerrain, TerrainMesh};
use regolith::contact::{
    ContactModel, ContactObject, ObjectForce, ObjectKind, ObjectOptions, build_objects,
};
use regolith::design::Design;
use regolith::design::wheel_mesh::{MeshResolution, WheelGeometry, generate};
use regolith::dynamics::{Kinematics, SpatialInertia, State, Sv, Workspace, integrate, kinematics};
use regolith::geometry::primitives::{RockParams, cuboid, height_field, icosphere, rock};
use regolith::geometry::{Bvh, TriMesh};
use regolith::model::Model;
use regolith::scene::Scene;
use regolith::scene::sim::{SimOptions, Simulation};

use crate::support::{assert_abs, assert_rel, repo_path, temp_dir, write_design};

/// A contact object on body 0 from a mesh in its own frame.
fn object(name: &str, mesh: TriMesh) -> ContactObject {
    let normals = (0..mesh.triangles.len() as u32)
        .map(|t| mesh.triangle_normal(t))
        .collect();
    let bounding_radius = mesh
        .vertices
        .iter()
        .map(|v| v.coords.norm())
        .fold(0.0, f64::max);
    let bvh = Bvh::build(&mesh);
    ContactObject {
        name: name.into(),
        kind: ObjectKind::Plate,
        body: 0,
        pose_bo: Isometry3::identity(),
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

/// Kinematics of one body at a pose, with a spatial velocity (about the world origin).
fn one_body(pose: Isometry3<f64>, v: Sv) -> Kinematics {
    Kinematics {
        origin: Vector3::zeros(),
        pose_wb: vec![pose],
        s: vec![Sv::ZERO],
        qd_joint: vec![0.0],
        v: vec![v],
        c: vec![Sv::ZERO],
        inertia: vec![SpatialInertia::ZERO],
    }
}

/// The contact force on one object at a pose, at rest.
fn press(pcm: &mut PcmTerrain, obj: &ContactObject, pose: Isometry3<f64>) -> ObjectForce {
    let kin = one_body(pose, Sv::ZERO);
    let mut f = [ObjectForce::ZERO];
    pcm.evaluate(std::slice::from_ref(obj), &kin, 5e-4, &mut f);
    f[0]
}

/// A flat terrain box with its top face at z = 0.
fn flat_box(half_x: f64, half_y: f64) -> TriMesh {
    cuboid(Vector3::new(half_x, half_y, 0.25)).transformed(&Isometry3::translation(0.0, 0.0, -0.25))
}

/// A flat height field at z = 0 with square cells of `cell` (m) over [−half, half]².
fn flat_field(half: f64, cell: f64) -> TriMesh {
    let n = (2.0 * half / cell).round() as usize + 1;
    height_field(
        n,
        n,
        cell,
        Point3::new(-half, -half, 0.0),
        &vec![0.0; n * n],
    )
}

fn terrain(mesh: TriMesh, material: Material, options: PcmOptions) -> PcmTerrain {
    PcmTerrain::new(
        vec![TerrainMesh::new("terrain", mesh, material).unwrap()],
        options,
    )
}

#[test]
fn a_rigid_cylinder_pressed_into_an_elastic_layer_matches_the_closed_form() {
    // F = (K/s) w 2r [r sin θ₀ − (r − δ) θ₀], cos θ₀ = (r − δ)/r: the radial penetration
    // u(θ) = r − (r − δ)/cos θ integrated over the contact arc (its vertical part)
    let (r, w) = (0.25, 0.15);
    let material = Material::default();
    let k = material.stiffness();
    let spacing = 2e-3;
    let geom = WheelGeometry {
        radius: r,
        width: w,
        grousers: None,
        segments: 1,
    };
    let wheel = generate(
        &geom,
        &MeshResolution {
            vertex_spacing: spacing,
            width_divisions: 4,
        },
    )
    .unwrap();
    let obj = object("wheel", wheel.mesh);
    for (what, mesh) in [
        ("flat box", flat_box(1.0, 1.0)),
        ("height field, 5 cm cells", flat_field(0.5, 0.05)),
    ] {
        let mut pcm = terrain(
            mesh,
            material,
            PcmOptions {
                search_depth: 0.02,
                ..PcmOptions::default()
            },
        );
        for ratio in [0.005, 0.02, 0.05] {
            let delta = ratio * r;
            let f = press(&mut pcm, &obj, Isometry3::translation(0.0, 0.0, r - delta));
            let th0 = ((r - delta) / r).acos();
            let reference = k * w * 2.0 * r * (r * th0.sin() - (r - delta) * th0);
            assert_rel(
                &format!(
                    "cylinder r {r} m on a {what}, δ/r = {ratio}, rim spacing {spacing} m: vertical force (N)"
                ),
                f.force_w.z,
                reference,
                0.02,
            );
        }
    }
}

#[test]
fn a_sphere_pressed_into_an_elastic_layer_matches_the_closed_form() {
    // penetration along the sphere normal: F = (K/s) ∫(R cos φ − (R − δ)) 2π R² sin φ dφ
    // = (K/s) π R δ² exactly
    let radius = 0.05;
    let material = Material::default();
    let k = material.stiffness();
    for level in [6u32] {
        let obj = object("sphere", icosphere(radius, level));
        let mut pcm = terrain(flat_box(1.0, 1.0), material, PcmOptions::default());
        for ratio in [0.01, 0.03, 0.05] {
            let delta = ratio * radius;
            let f = press(
                &mut pcm,
                &obj,
                Isometry3::translation(0.0, 0.0, radius - delta),
            );
            let reference = k * PI * radius * delta * delta;
            assert_rel(
                &format!("sphere R {radius} m, icosphere level {level}, δ/R = {ratio}: force (N)"),
                f.force_w.z,
                reference,
                0.02,
            );
        }
    }
}

/// A plate whose bottom (z = 0, normals down) is a grid of `cell` (m) over `half_x` × `half_y`:
/// an open surface, enough for contact, with many elements.
fn gridded_plate(half_x: f64, half_y: f64, cell: f64) -> TriMesh {
    let nx = (2.0 * half_x / cell).round() as usize + 1;
    let ny = (2.0 * half_y / cell).round() as usize + 1;
    let mut m = height_field(
        nx,
        ny,
        cell,
        Point3::new(-half_x, -half_y, 0.0),
        &vec![0.0; nx * ny],
    );
    for t in &mut m.triangles {
        t.swap(1, 2);
    }
    m
}

#[test]
fn a_flat_box_pressed_flat_into_a_finely_meshed_layer_feels_uniform_pressure() {
    let material = Material::default();
    let k = material.stiffness();
    // 2.5 cm plate cells over 2 cm terrain cells: every element straddles several terrain
    // triangles
    let obj = object("plate", gridded_plate(0.15, 0.1, 0.025));
    let mut pcm = terrain(flat_field(0.5, 0.02), material, PcmOptions::default());
    let delta = 1e-3;
    let f = press(
        &mut pcm,
        &obj,
        Isometry3::translation(0.013, -0.007, -delta),
    );
    let p_ref = k * delta;
    let mut worst: f64 = 0.0;
    for c in pcm.contacts() {
        let p = c.normal_force_w.norm() / c.area;
        worst = worst.max((p / p_ref - 1.0).abs());
    }
    eprintln!(
        "{} plate elements in contact; worst element pressure deviation {worst:.2e} of (K/s) δ = {p_ref:.4e} Pa",
        pcm.contacts().len()
    );
    assert_eq!(pcm.contacts().len(), obj.mesh.triangles.len());
    assert!(worst < 1e-9, "element pressures deviate by {worst:.3e}");
    assert_rel(
        "plate total force (N)",
        f.force_w.z,
        p_ref * 0.3 * 0.2,
        1e-9,
    );
    let centre = f.moment_about(&Point3::new(0.013, -0.007, -delta));
    assert_abs(
        "plate moment about its centre (N·m)",
        centre.norm(),
        0.0,
        1e-9 * f.force_w.z,
    );
}

#[test]
fn a_wheel_on_a_flat_terrain_box_feels_what_it_feels_on_the_rigid_plane() {
    // same K/s, d, μ: the PCM's clipping, steep-face hand-over and anchors reduce to the rigid
    // plane's exactly, grouser flanks included
    let material = Material::default();
    let geom = WheelGeometry {
        radius: 0.2,
        width: 0.12,
        grousers: Some(regolith::design::wheel_mesh::GrouserGeometry {
            count: 18,
            height: 0.01,
            thickness: 0.004,
            form: regolith::design::wheel_mesh::GrouserForm::Straight,
        }),
        segments: 1,
    };
    let wheel = generate(
        &geom,
        &MeshResolution {
            vertex_spacing: 0.003,
            width_divisions: 6,
        },
    )
    .unwrap();
    let obj = object("wheel", wheel.mesh);
    let pose = Isometry3::from_parts(
        Translation3::new(0.01, 0.02, 0.21 - 4e-3),
        UnitQuaternion::from_euler_angles(0.02, 0.3, 0.0),
    );
    // rolling and sinking a little: damping acts
    let v = Sv::new(Vector3::new(0.0, 1.0, 0.0), Vector3::new(0.15, 0.0, -0.01));
    let v = Sv::new(v.ang, v.lin - v.ang.cross(&pose.translation.vector));
    let kin = one_body(pose, v);
    let mut pcm = terrain(flat_box(1.0, 1.0), material, PcmOptions::default());
    let mut plane = PlaneContact::new(
        Plane {
            point_w: Point3::origin(),
            normal_w: Vector3::z(),
            stiffness: material.stiffness(),
            damping: material.damping,
            anchor: AnchorLaw {
                stiffness_per_area: material.shear_stiffness(),
                damping_time: 5e-4,
                friction: material.friction,
            },
        },
        std::slice::from_ref(&obj),
    );
    let (mut fp, mut fr) = ([ObjectForce::ZERO], [ObjectForce::ZERO]);
    pcm.evaluate(std::slice::from_ref(&obj), &kin, 5e-4, &mut fp);
    plane.evaluate(std::slice::from_ref(&obj), &kin, 5e-4, &mut fr);
    let err = (fp[0].force_w - fr[0].force_w).norm() / fr[0].force_w.norm();
    let err_m = (fp[0].moment_world_origin - fr[0].moment_world_origin).norm()
        / fr[0].moment_world_origin.norm();
    eprintln!(
        "wheel on PCM box {:?} N vs rigid plane {:?} N ({} vs {} elements)",
        fp[0].force_w, fr[0].force_w, fp[0].elements, fr[0].elements
    );
    assert_eq!(fp[0].elements, fr[0].elements);
    assert_abs("relative force difference PCM vs plane", err, 0.0, 1e-12);
    assert_abs("relative moment difference PCM vs plane", err_m, 0.0, 1e-12);
}

#[test]
fn the_top_height_of_a_half_buried_rock_is_found_by_a_vertical_ray() {
    let r = RockPlacement {
        x: 1.0,
        y: -0.5,
        radius: 0.2,
        aspect: 0.6,
        buried: 0.5,
        yaw: 0.4,
        roughness: 0.0,
        subdivisions: 4,
        seed: 3,
    };
    let pcm = terrain(r.mesh(), Material::default(), PcmOptions::default());
    let top = pcm
        .top_height(1.0, -0.5)
        .expect("the rock is under its centre");
    // an icosphere level 4 under-reaches the ellipsoid's top (0.12 m) by < 0.3 %
    assert_abs("rock top height (m)", top, 0.12, 0.12 * 3e-3);
    assert_eq!(
        pcm.top_height(1.5, -0.5),
        None,
        "beside the rock there is none"
    );
    // off-centre: the ellipsoid z = c √(1 − ρ²/a²)
    let h = pcm.top_height(1.1, -0.5).unwrap();
    assert_abs(
        "rock height 0.1 m off centre (m)",
        h,
        0.12 * (0.75f64).sqrt(),
        1e-3,
    );
}

/// Random object rock against a random terrain (rock or bumpy height field), both through the
/// AABB trees and by brute force: the same elements, the same forces, bit for bit.
fn contact_sets_agree(seed_a: u64, seed_b: u64, field: bool, dir: [f64; 3], depth: f64, yaw: f64) {
    let terrain_mesh = if field {
        let n = 21;
        let mut rng = regolith::geometry::primitives::SplitMix64::new(seed_b);
        let h: Vec<f64> = (0..n * n).map(|_| 0.03 * rng.next_f64()).collect();
        height_field(n, n, 0.03, Point3::new(-0.3, -0.3, 0.0), &h)
    } else {
        rock(&RockParams {
            half_axes: Vector3::new(0.25, 0.2, 0.15),
            roughness: 0.3,
            subdivisions: 3,
            seed: seed_b,
            flat_bottom_z: None,
        })
    };
    let obj_mesh = rock(&RockParams {
        half_axes: Vector3::new(0.08, 0.06, 0.05),
        roughness: 0.25,
        subdivisions: 2,
        seed: seed_a,
        flat_bottom_z: None,
    });
    let obj = object("rock", obj_mesh);
    let d = Vector3::from(dir);
    let d = if d.norm() < 1e-3 {
        Vector3::z()
    } else {
        d.normalize()
    };
    let d = if field {
        Vector3::new(0.3 * d.x, 0.3 * d.y, 1.0).normalize()
    } else {
        d
    };
    // place the object so that it just reaches into the terrain along −d
    let base = pcm_probe_distance(&terrain_mesh, &d);
    let pose = Isometry3::from_parts(
        Translation3::from(d * (base + 0.05 - depth)),
        UnitQuaternion::from_euler_angles(0.3 * yaw, -0.2 * yaw, yaw),
    );
    let run = |bp: BroadPhase| {
        let mut pcm = terrain(
            terrain_mesh.clone(),
            Material::default(),
            PcmOptions {
                broad_phase: bp,
                ..PcmOptions::default()
            },
        );
        let f = press(&mut pcm, &obj, pose);
        (f, pcm.contacts().to_vec())
    };
    let (ft, ct) = run(BroadPhase::Tree);
    let (fb, cb) = run(BroadPhase::BruteForce);
    let ids = |c: &[regolith::contact::pcm::ElementContact]| {
        c.iter().map(|e| (e.element, e.claims)).collect::<Vec<_>>()
    };
    assert_eq!(ids(&ct), ids(&cb), "contact elements (element, claims)");
    assert_eq!(ct, cb, "element contacts");
    assert_eq!(ft.force_w, fb.force_w, "total force");
    eprintln!(
        "random pair: {} elements in contact, force {:.3e} N",
        ct.len(),
        ft.force_w.norm()
    );
}

/// Distance from the origin along d to the terrain's outer surface (a ray from outside).
fn pcm_probe_distance(mesh: &TriMesh, d: &Vector3<f64>) -> f64 {
    let bvh = Bvh::build(mesh);
    let far = 10.0;
    let hit = bvh.ray_cast(mesh, &Point3::from(d * far), &-d, 2.0 * far);
    far - hit.map_or(far, |h| h.t)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn aabb_tree_contact_sets_equal_brute_force_on_random_mesh_pairs(
        seed_a in 1u64..1_000_000,
        seed_b in 1u64..1_000_000,
        field in any::<bool>(),
        dir in proptest::array::uniform3(-1.0f64..1.0),
        depth in 0.0f64..0.009,
        yaw in -3.0f64..3.0,
    ) {
        contact_sets_agree(seed_a, seed_b, field, dir, depth, yaw);
    }
}

// ---------------------------------------------------------------------------------------------
// dynamics: a floating body with a collision shape on PCM terrain

const BODY_TOML: &str = r#"
[design]
name = "body"
urdf = "robot.urdf"
"#;

/// A single floating link with one collision shape (URDF `<geometry>` text).
fn floating_body(
    name: &str,
    mass: f64,
    inertia: [f64; 3],
    geometry: &str,
) -> (Model, Vec<ContactObject>) {
    let urdf = format!(
        r#"<?xml version="1.0"?>
<robot name="{name}">
  <link name="body">
    <inertial><origin xyz="0 0 0"/><mass value="{mass}"/>
      <inertia ixx="{}" ixy="0" ixz="0" iyy="{}" iyz="0" izz="{}"/></inertial>
    <collision><origin xyz="0 0 0"/><geometry>{geometry}</geometry></collision>
  </link>
</robot>
"#,
        inertia[0], inertia[1], inertia[2]
    );
    let path = write_design(name, &urdf, BODY_TOML);
    let model = Model::compile(&Design::load(&path).unwrap()).unwrap();
    let objects = build_objects(
        &model,
        &ObjectOptions {
            vertex_spacing: None,
            collision_shapes: true,
            plate: None,
            width_divisions: None,
            grid_spacing: None,
        },
        path.parent().unwrap(),
    )
    .unwrap();
    (model, objects)
}

/// Steps a floating body under gravity against one contact model.
struct Stepper<'a> {
    model: &'a Model,
    objects: &'a [ContactObject],
    state: State,
    ws: Workspace,
    forces: Vec<ObjectForce>,
    prescribed: Vec<bool>,
}

impl<'a> Stepper<'a> {
    fn new(model: &'a Model, objects: &'a [ContactObject], pose: Isometry3<f64>) -> Self {
        let mut state = State::new(model);
        state.root_pose = pose;
        Self {
            model,
            objects,
            state,
            ws: Workspace::new(model),
            forces: vec![ObjectForce::ZERO; objects.len()],
            prescribed: vec![false; model.n_dof],
        }
    }

    fn step(&mut self, contact: &mut dyn ContactModel, dt: f64) {
        self.ws.begin_step();
        kinematics::forward(self.model, &self.state, &mut self.ws.kin);
        for f in &mut self.forces {
            *f = ObjectForce::ZERO;
        }
        contact.evaluate(self.objects, &self.ws.kin, dt, &mut self.forces);
        for (k, o) in self.objects.iter().enumerate() {
            self.ws.f_ext[o.body] += self.forces[k].spatial;
        }
        self.ws
            .assemble(self.model, &Vector3::new(0.0, 0.0, -9.81))
            .unwrap();
        self.ws
            .joint_forces(self.model, &self.state, &self.prescribed);
        self.ws.solve(self.model, &self.state, dt).unwrap();
        integrate::integrate(self.model, &mut self.state, &self.ws, dt);
    }

    fn position(&self) -> Vector3<f64> {
        self.state.root_pose.translation.vector
    }

    fn velocity(&self) -> Vector3<f64> {
        Vector3::new(self.state.v[3], self.state.v[4], self.state.v[5])
    }
}

/// A plane inclined by `alpha` (rising along +x) through the origin: a large tilted box.
fn incline(alpha: f64) -> (TriMesh, Rotation3<f64>) {
    let rot = Rotation3::from_axis_angle(&Vector3::y_axis(), -alpha);
    let pose = Isometry3::from_parts(
        Translation3::from(rot * Vector3::new(0.0, 0.0, -0.25)),
        UnitQuaternion::from_rotation_matrix(&rot),
    );
    (cuboid(Vector3::new(3.0, 1.0, 0.25)).transformed(&pose), rot)
}

/// A 10 kg block 0.2 × 0.2 × 0.1 m resting on an incline of `alpha` with μ; returns the
/// displacement along the slope (m) at each step.
fn block_on_incline(alpha: f64, mu: f64, seconds: f64, dt: f64) -> Vec<(f64, f64)> {
    let (m, a, b, c) = (10.0, 0.2, 0.2, 0.1);
    let inertia = [
        m * (b * b + c * c) / 12.0,
        m * (a * a + c * c) / 12.0,
        m * (a * a + b * b) / 12.0,
    ];
    let (model, objects) = floating_body(
        &format!("block{alpha:.3}"),
        m,
        inertia,
        &format!("<box size=\"{a} {b} {c}\"/>"),
    );
    let (mesh, rot) = incline(alpha);
    let material = Material {
        friction: mu,
        ..Material::default()
    };
    let mut pcm = terrain(mesh, material, PcmOptions::default());
    // start at the static penetration, at rest
    let delta = m * 9.81 * alpha.cos() / (material.stiffness() * a * b);
    let normal = rot * Vector3::z();
    let up_slope = rot * Vector3::x();
    let pose = Isometry3::from_parts(
        Translation3::from(normal * (0.5 * c - delta)),
        UnitQuaternion::from_rotation_matrix(&rot),
    );
    let mut s = Stepper::new(&model, &objects, pose);
    let x0 = s.position();
    let steps = (seconds / dt).round() as usize;
    let mut out = Vec::with_capacity(steps);
    for _ in 0..steps {
        s.step(&mut pcm, dt);
        out.push((s.state.time, (s.position() - x0).dot(&up_slope)));
    }
    out
}

#[test]
fn a_block_on_an_incline_below_the_friction_angle_creeps_less_than_a_millimetre_in_ten_seconds() {
    let (alpha, mu) = (20f64.to_radians(), 0.5);
    assert!(alpha.tan() < mu);
    let track = block_on_incline(alpha, mu, 10.0, 5e-4);
    let creep = track.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
    eprintln!(
        "block at rest on a 20° incline, μ = 0.5 (atan μ = 26.6°), dt 5e-4 s: creep over 10 s {creep:.3e} m"
    );
    assert!(creep < 1e-3, "the block crept {creep:.3e} m (limit 1e-3 m)");
}

#[test]
fn a_block_on_an_incline_above_the_friction_angle_slides_with_the_closed_form_acceleration() {
    let (alpha, mu) = (35f64.to_radians(), 0.5);
    let g = 9.81;
    let reference = g * (alpha.sin() - mu * alpha.cos());
    let track = block_on_incline(alpha, mu, 1.0, 5e-4);
    // fit s(t) = s0 + v0 t + a t²/2 over [0.2, 1.0] s by least squares (down the slope: −s)
    let pts: Vec<(f64, f64)> = track
        .iter()
        .filter(|p| p.0 >= 0.2)
        .map(|p| (p.0, -p.1))
        .collect();
    let a = quadratic_fit_acceleration(&pts);
    assert_rel(
        "block sliding down 35°, μ 0.5: acceleration (m/s²)",
        a,
        reference,
        0.02,
    );
}

/// Least-squares fit of s = c0 + c1 t + c2 t²; returns 2 c2.
fn quadratic_fit_acceleration(pts: &[(f64, f64)]) -> f64 {
    let t_mid = pts.iter().map(|p| p.0).sum::<f64>() / pts.len() as f64;
    let mut ata = nalgebra::Matrix3::<f64>::zeros();
    let mut atb = Vector3::<f64>::zeros();
    for &(t, s) in pts {
        let t = t - t_mid;
        let row = Vector3::new(1.0, t, t * t);
        ata += row * row.transpose();
        atb += row * s;
    }
    let c = ata.lu().solve(&atb).unwrap();
    2.0 * c[2]
}

/// Drop a 1 kg sphere (R 5 cm) from 5 cm onto a layer with damping d; returns the energy at
/// each apex relative to the start, the final speed (m/s), the final contact force (N, up) and
/// the initial energy (J).
fn bouncing_sphere(damping: f64, dt: f64, bounces: usize) -> (Vec<f64>, f64, f64, f64) {
    let (m, r) = (1.0, 0.05);
    let i = 0.4 * m * r * r;
    let (model, objects) = floating_body(
        &format!("sphere{damping}-{dt:.3e}"),
        m,
        [i, i, i],
        &format!("<sphere radius=\"{r}\"/>"),
    );
    let material = Material {
        damping,
        ..Material::default()
    };
    let mut pcm = terrain(flat_box(1.0, 1.0), material, PcmOptions::default());
    let h = 0.05;
    let mut s = Stepper::new(&model, &objects, Isometry3::translation(0.0, 0.0, r + h));
    let g = 9.81;
    let energy = |s: &Stepper| 0.5 * m * s.velocity().norm_squared() + m * g * s.position().z;
    let e0 = energy(&s);
    let mut apexes = Vec::new();
    let mut vz_prev = 0.0;
    let mut steps = 0usize;
    while apexes.len() < bounces && steps < 20_000_000 {
        s.step(&mut pcm, dt);
        steps += 1;
        let vz = s.velocity().z;
        // an apex out of contact: vz turns from up to down
        if vz_prev > 0.0 && vz <= 0.0 && s.forces[0].elements == 0 {
            apexes.push((energy(&s) - e0) / e0);
        }
        vz_prev = vz;
        if damping > 0.0 && s.state.time > 3.0 {
            break;
        }
    }
    (apexes, s.velocity().norm(), s.forces[0].force_w.z, e0)
}

#[test]
fn an_undamped_bouncing_sphere_keeps_its_energy_to_half_a_percent_and_the_error_halves_with_dt() {
    // F = (K/s) π R δ² = k δ²: the stiffest point of a bounce from h = 5 cm has
    // ω² = dF/dδ / m = 2 k δ_max / m, with k δ_max³ / 3 = m g (h + δ_max)
    let (m, r, h, g) = (1.0, 0.05, 0.05, 9.81);
    let k = Material::default().stiffness() * PI * r;
    let mut dmax = 0.005;
    for _ in 0..50 {
        dmax = (3.0 * m * g * (h + dmax) / k).cbrt();
    }
    let omega = (2.0 * k * dmax / m).sqrt();
    let dt1 = 0.1 * 2.0 / omega;
    let mut errs = Vec::new();
    for dt in [dt1, 0.5 * dt1] {
        let (apexes, _, _, _) = bouncing_sphere(0.0, dt, 10);
        assert_eq!(apexes.len(), 10, "ten bounces");
        let worst = apexes.iter().fold(0.0_f64, |a, e| a.max(e.abs()));
        eprintln!(
            "sphere bouncing, d = 0, dt = {dt:.3e} s (ω dt = {:.3}): energy error at 10 apexes, worst {worst:.3e}; last {:.3e}",
            omega * dt,
            apexes[9]
        );
        errs.push(worst);
    }
    assert!(
        errs[0] <= 5e-3,
        "energy error {:.3e} at dt = 0.1·2/ω exceeds 0.5 %",
        errs[0]
    );
    let ratio = errs[0] / errs[1];
    eprintln!("energy error ratio dt / (dt/2): {ratio:.3}");
    assert!(
        ratio >= 1.7,
        "halving dt should (at least) halve the energy error: ratio {ratio:.3}"
    );
}

#[test]
fn a_damped_bouncing_sphere_comes_to_rest_on_the_layer() {
    let (apexes, speed, load, _) = bouncing_sphere(5e5, 2e-4, 50);
    eprintln!(
        "sphere with d = 5e5 Pa·s/m: {} apexes after the drop, final speed {speed:.3e} m/s, contact force {load:.5} N",
        apexes.len()
    );
    assert!(
        speed < 1e-3,
        "the sphere still moves at {speed:.3e} m/s after 3 s"
    );
    assert_rel(
        "contact force at rest against the weight (N)",
        load,
        9.81,
        1e-3,
    );
}

// ---------------------------------------------------------------------------------------------
// the free-carriage rig: a torque-driven wheel against a step

/// Run the single-wheel bed on the free-carriage rig against a step of height `h` (m) whose
/// near face is 1 mm ahead of where the settled wheel touches its lip. Returns the metrics.
fn climb(h: f64, mu: f64, stiffness: f64, dt: f64) -> std::collections::BTreeMap<String, f64> {
    let design = Design::load(&repo_path("designs/single-wheel/single-wheel.toml")).unwrap();
    let model = Model::compile(&design).unwrap();
    let r = design.wheels[0].params.radius;
    let (load, moving_mass) = (100.0, 5.3929);
    let weight = load + moving_mass * 9.81;
    // settled on the floor: δ from the plane's cylinder law, (K/s) w (4/3) √(2r) δ^{3/2} ≈ W
    let w = 0.15;
    let delta_f = (weight / (stiffness * w * 4.0 / 3.0 * (2.0 * r).sqrt())).powf(2.0 / 3.0);
    let x_step = (r * r - (r - delta_f - h).powi(2)).sqrt() + 1e-3;
    let text = format!(
        r#"
name = "free-carriage-step-test"
duration = 4.5
[terrain]
friction = {mu}
ground_stiffness = {stiffness}
rocks = [ {{ kind = "step", x = {x_step}, height = {h}, width = 1.0, depth = 1.0 }} ]
[rig]
kind = "free-carriage"
load = {load}
settle = 0.5
torque_rate = 20.0
torque = 60.0
[fidelity]
vertex_spacing = 0.002
dt = {dt}
"#
    );
    let dir = temp_dir(&format!("climb-{h:.5}-{mu}-{stiffness:.0e}"));
    let scene = Scene::from_text(&dir.join("scene.toml"), &text).unwrap();
    let sim = Simulation::new(
        &model,
        &scene,
        SimOptions {
            record_series: false,
            ..SimOptions::default()
        },
    )
    .unwrap();
    let out = sim.run();
    assert!(out.complete(), "the run failed: {:?}", out.failure);
    let _ = weight;
    out.metrics
}

#[test]
fn the_free_carriage_wheel_climbs_a_step_below_the_friction_limit_and_fails_above_it() {
    // a wheel pushed only by its own torque, held by nothing horizontally, climbs a step once
    // the lip alone carries it: the lip force is then vertical, at β from the lip normal
    // (cos β = (r − h)/r), so it needs tan β ≤ μ: h < r (1 − 1/√(1 + μ²))
    let r = 0.25;
    let mu: f64 = 0.8;
    let h_c = r * (1.0 - 1.0 / (1.0 + mu * mu).sqrt());
    for (factor, expect) in [(0.95, true), (1.05, false)] {
        let h = factor * h_c;
        let m = climb(h, mu, 2.0e8, 5e-4);
        let climbed = m["climbed"] > 0.5;
        let beta = ((r - h) / r).acos();
        let needed = (100.0 + 5.3929 * 9.81) * r * beta.sin();
        eprintln!(
            "step {h:.4} m = {factor} × h_c ({h_c:.4} m, μ {mu}): climbed {climbed}, lift-off torque {:?} N·m (quasi-static W r sin β = {needed:.2} N·m), peak torque {:.2} N·m",
            m.get("lift_torque_nm"),
            m["peak_torque_nm"],
        );
        if expect {
            assert_rel(
                "torque at lift-off against W r sin β (N·m)",
                m.get("lift_torque_nm").copied().unwrap_or(0.0),
                needed,
                0.1,
            );
        }
        assert_eq!(
            climbed, expect,
            "step of {h:.4} m ({factor} × the critical {h_c:.4} m): climbed = {climbed}, expected {expect}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// scenes: terrain.rocks, the hard DEM

fn scene_from(name: &str, text: &str) -> Result<Scene, regolith::Error> {
    let dir = temp_dir(name);
    Scene::from_text(&dir.join("scene.toml"), text)
}

#[test]
fn every_rock_kind_parses_and_a_field_is_the_same_for_the_same_seed() {
    let dir = temp_dir("rock-kinds");
    regolith::geometry::save_obj(&dir.join("rock.obj"), &icosphere(0.1, 2)).unwrap();
    let text = r#"
[terrain]
friction = 0.6
rocks = [
  { kind = "step", x = 1.0, height = 0.08, width = 2.0, depth = 1.0 },
  { kind = "box", x = 2.0, y = 0.5, length = 0.3, width = 0.2, height = 0.1, yaw_deg = 30, friction = 0.9 },
  { kind = "rock", x = 3.0, y = -0.4, radius = 0.15, buried = 0.3, seed = 5, youngs_modulus = 4e6 },
  { kind = "field", seed = 11, count = 20, radius_min = 0.03, radius_max = 0.12, area = [4.0, 6.0, -1.0, 1.0], buried = 0.4 },
  { kind = "mesh", file = "rock.obj", x = 7.0, y = 0.2, z = 0.05, yaw_deg = 45 },
]
"#;
    let scene = Scene::from_text(&dir.join("scene.toml"), text).unwrap();
    assert_eq!(scene.rocks.len(), 5);
    // defaults: the hard ground's penalty and friction
    let m = scene.rocks[0].material;
    assert_rel("default rock K/s (Pa/m)", m.stiffness(), 2e8, 1e-12);
    assert_eq!(m.friction, 0.6);
    assert_eq!(scene.rocks[1].material.friction, 0.9);
    assert_rel(
        "rock with E = 4 MPa: K/s (Pa/m)",
        scene.rocks[2].material.stiffness(),
        4e8,
        1e-12,
    );
    let again = Scene::from_text(&dir.join("scene.toml"), text).unwrap();
    assert_eq!(
        scene.rocks[3].mesh(),
        again.rocks[3].mesh(),
        "same seed, same field"
    );
    let pcm = regolith::scene::rocks::build_pcm(&scene, &Rotation3::identity())
        .unwrap()
        .unwrap();
    // step, box, rock, one mesh per field rock, the mesh file
    assert!(
        pcm.meshes().len() >= 4 + 15,
        "{} meshes",
        pcm.meshes().len()
    );
    let top = pcm.top_height(1.5, 0.0).unwrap();
    assert_abs("step top under (1.5, 0) (m)", top, 0.08, 1e-12);
    let top = pcm.top_height(7.0, 0.2).unwrap();
    assert_abs("mesh-file rock top (m)", top, 0.15, 1e-9);
}

#[test]
fn a_bad_rock_key_is_reported_with_its_index_key_and_line() {
    let text = r#"
[terrain]
rocks = [
  { kind = "rock", x = 1.0, radius = 0.1 },
  { kind = "rock", x = 2.0, radiuss = 0.1 },
  { kind = "step", x = 1.0, height = 0.05, poisson_ratio = 0.5 },
  { kind = "boulder", x = 1.0 },
]
"#;
    let err = scene_from("bad-rocks", text).unwrap_err();
    let msgs: Vec<String> = err.input_errors().iter().map(|e| e.to_string()).collect();
    let all = msgs.join("\n");
    eprintln!("{all}");
    for (what, line) in [
        ("terrain.rocks[1].radiuss", 5),
        ("terrain.rocks[2].poisson_ratio", 6),
        ("terrain.rocks[3].kind", 7),
    ] {
        let e = err
            .input_errors()
            .into_iter()
            .find(|e| e.what.as_deref() == Some(what))
            .unwrap_or_else(|| panic!("no error about {what} in:\n{all}"));
        assert_eq!(e.line, Some(line), "{what}: {e}");
    }
}

#[test]
fn a_rover_parks_on_a_hard_dem_through_the_pcm() {
    // a flat 4 m × 4 m DEM at z = 0 with a 3 cm bump far from the rover: the rigid plane is
    // gone, the DEM alone carries the rover
    let dir = temp_dir("hard-dem");
    let mut grid = String::from("ncols 41\nnrows 41\nxllcenter -2\nyllcenter -2\ncellsize 0.1\n");
    for r in 0..41 {
        let row: Vec<String> = (0..41)
            .map(|c| {
                if r == 5 && c == 35 {
                    "0.03".into()
                } else {
                    "0".to_string()
                }
            })
            .collect();
        grid.push_str(&row.join(" "));
        grid.push('\n');
    }
    std::fs::write(dir.join("flat.asc"), grid).unwrap();
    let text = "duration = 1.0\nwindow = [0.5, 1.0]\n[terrain]\ndem = \"flat.asc\"\n[rig]\nkind = \"park\"\nsettle = 0.5\n";
    let scene = Scene::from_text(&dir.join("scene.toml"), text).unwrap();
    let design = Design::load(&repo_path("designs/lunar-4w/lunar-4w.toml")).unwrap();
    let model = Model::compile(&design).unwrap();
    let out = Simulation::new(&model, &scene, SimOptions::default())
        .unwrap()
        .run();
    assert!(out.complete(), "{:?}", out.failure);
    let load: f64 = model
        .wheels
        .iter()
        .map(|w| out.metrics[&format!("wheel_load_n.{}", w.name)])
        .sum();
    assert_rel(
        "wheel loads on the DEM against the weight (N)",
        load,
        model.mass * 9.81,
        0.02,
    );
}

#[test]
fn the_standard_pcm_scenes_load_with_their_rocks() {
    let scene = Scene::load(&repo_path("objectives/scenes/step-obstacle.toml")).unwrap();
    assert_eq!(scene.rocks.len(), 1);
    let soft = Scene::load(&repo_path("objectives/scenes/rock-field-soft-soil.toml")).unwrap();
    assert_eq!(soft.rocks.len(), 1, "the soft-soil rock field parses");
    let carriage = Scene::load(&repo_path("objectives/scenes/free-carriage-step.toml")).unwrap();
    assert_eq!(carriage.rig.kind.name(), "free-carriage");
}
