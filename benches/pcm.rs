//! PCM contact evaluations per second: a grousered wheel (r 0.15 m, b 0.15 m, 16 straight
//! grousers 10 mm × 3 mm, the lunar-4w wheel) rolling across a seeded rock field (30 rocks,
//! r 4–12 cm, 40 % buried, 2 m × 1 m), touching a rock at every pose.
//!
//! `cargo bench --bench pcm`; the figure is criterion's throughput (elem/s = evaluations/s).

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use regolith::contact::pcm::sources::RockField;
use regolith::contact::pcm::{Material, PcmOptions, PcmTerrain, TerrainMesh};
use regolith::contact::{ContactModel, ContactObject, ObjectForce, ObjectKind};
use regolith::design::wheel_mesh::{
    GrouserForm, GrouserGeometry, WheelGeometry, default_resolution, generate,
};
use regolith::dynamics::{Kinematics, SpatialInertia, Sv};
use regolith::geometry::{Bvh, TriMesh};

fn wheel_object() -> ContactObject {
    let geom = WheelGeometry {
        radius: 0.15,
        width: 0.15,
        grousers: Some(GrouserGeometry {
            count: 16,
            height: 0.01,
            thickness: 0.003,
            form: GrouserForm::Straight,
        }),
        segments: 1,
    };
    let res = default_resolution(&geom);
    let mesh: TriMesh = generate(&geom, &res).unwrap().mesh;
    let normals = (0..mesh.triangles.len() as u32)
        .map(|t| mesh.triangle_normal(t))
        .collect();
    let bvh = Bvh::build(&mesh);
    ContactObject {
        name: "wheel".into(),
        kind: ObjectKind::Wheel(0),
        body: 0,
        pose_bo: Isometry3::identity(),
        bounding_radius: 0.16,
        normals,
        wheel: None,
        flex: None,
        envelope: None,
        homogenised: false,
        bvh,
        mesh,
    }
}

fn kinematics(pose: Isometry3<f64>) -> Kinematics {
    // rolling at 0.1 m/s: ω = v / r about +y
    let v = Sv::new(
        Vector3::new(0.0, 0.1 / 0.16, 0.0),
        Vector3::new(0.1, 0.0, 0.0)
            - Vector3::new(0.0, 0.1 / 0.16, 0.0).cross(&pose.translation.vector),
    );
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

fn bench(c: &mut Criterion) {
    let field = RockField {
        seed: 7,
        count: 30,
        radius_min: 0.04,
        radius_max: 0.12,
        size_exponent: 2.5,
        area: [0.0, 2.0, -0.5, 0.5],
        buried: 0.4,
        aspect: 0.8,
        roughness: 0.25,
        subdivisions: 3,
    };
    let triangles = field.mesh().triangles.len();
    // one terrain mesh per rock, as the scene builds a field
    let meshes = field
        .place()
        .iter()
        .map(|r| TerrainMesh::new("rock", r.mesh(), Material::default()).unwrap())
        .collect();
    let mut pcm = PcmTerrain::new(meshes, PcmOptions::default());
    let objects = [wheel_object()];
    let mut forces = [ObjectForce::ZERO];
    // poses on top of every rock, 8 per rock (a little ahead and turned), each lowered until
    // the wheel reaches 1 mm into the rock
    let mut kins = Vec::new();
    for r in field.place() {
        let Some(top) = pcm.top_height(r.x, r.y) else {
            continue;
        };
        for k in 0..8 {
            let dx = -0.02 + 0.005 * k as f64;
            let rot = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 0.1 * k as f64);
            let mut z = top + 0.17;
            loop {
                let kin = kinematics(Isometry3::from_parts(
                    Translation3::new(r.x + dx, r.y, z),
                    rot,
                ));
                forces[0] = ObjectForce::ZERO;
                pcm.evaluate(&objects, &kin, 5e-4, &mut forces);
                if forces[0].max_penetration >= 1e-3 || z < top - 0.05 {
                    kins.push(kin);
                    break;
                }
                z -= 2e-4;
            }
        }
    }
    // warm-up and a census of the contacts
    let (mut elements, mut touching) = (0usize, 0usize);
    let before = *pcm.pcm_counters();
    for k in &kins {
        forces[0] = ObjectForce::ZERO;
        pcm.evaluate(&objects, k, 5e-4, &mut forces);
        elements += forces[0].elements;
        touching += (forces[0].elements > 0) as usize;
    }
    let cnt = *pcm.pcm_counters();
    let evals = (cnt.evaluations - before.evaluations) as f64;
    eprintln!(
        "wheel {} triangles, rock field {} rocks / {triangles} triangles; {} poses, {touching} in contact, {:.1} elements per pose; per evaluation {:.0} candidate pairs, {:.1} claims",
        objects[0].mesh.triangles.len(),
        field.place().len(),
        kins.len(),
        elements as f64 / kins.len() as f64,
        (cnt.candidate_pairs - before.candidate_pairs) as f64 / evals,
        (cnt.claims - before.claims) as f64 / evals,
    );
    let mut group = c.benchmark_group("pcm");
    group.throughput(Throughput::Elements(1));
    let mut i = 0;
    group.bench_function("grousered wheel on a rock field (one evaluation)", |b| {
        b.iter(|| {
            forces[0] = ObjectForce::ZERO;
            pcm.evaluate(
                &objects,
                black_box(&kins[i % kins.len()]),
                5e-4,
                &mut forces,
            );
            i += 1;
            black_box(forces[0].force_w)
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
