//! Silhouette edges found by the compute pass are exactly those the CPU finds.

use penumbra_render::SceneGpu;
use penumbra_render::silhouette::gpu::{AdjacencyGpu, SilhouettePass, adjacency_layout};
use penumbra_render::silhouette::{AdjacencyMesh, LightSource, SilhouetteEdge, silhouette_edges};

use crate::gpu;

fn sorted(mut v: Vec<SilhouetteEdge>) -> Vec<SilhouetteEdge> {
    v.sort();
    v
}

/// Every light of the default scene, the two-light example and (when ../shared/models is
/// there) the real meshes: the GPU's silhouette edges are the CPU's, edge for edge.
#[test]
fn gpu_silhouettes_are_the_cpus() {
    let gpu = gpu();
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut scenes = vec![
        "default".to_string(),
        repo.join("examples/two-lights.toml").display().to_string(),
    ];
    if penumbra_scene::shared_models::for_test("stanford-bunny.obj").is_some() {
        scenes.push(repo.join("examples/models.toml").display().to_string());
    }
    let layout = adjacency_layout(gpu);
    let mut pass = SilhouettePass::new(gpu, &layout);
    for spec in &scenes {
        let scene = penumbra_scene::load_scene(spec).expect("scene");
        let sg = SceneGpu::new(gpu, &scene);
        let adj = AdjacencyGpu::build(gpu, &sg, &layout).expect("adjacency");
        let mesh = AdjacencyMesh::build(&scene);
        for light in &scene.lights {
            let src = LightSource::of(light);
            let cpu = sorted(silhouette_edges(&mesh, src));
            let on_gpu = sorted(pass.run(gpu, &adj, src.to_vec4().to_array()).expect("run"));
            assert!(cpu.len() > 10, "{spec}: a silhouette ({})", cpu.len());
            assert_eq!(
                on_gpu,
                cpu,
                "{spec}: {} GPU edges, {} CPU",
                on_gpu.len(),
                cpu.len()
            );
        }
    }
}
