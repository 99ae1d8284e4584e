//! The emitter's samples on the GPU (`shaders/common/emitter.wgsl`, what `ray-traced` draws)
//! are the reference's (`penumbra_reference::sampling`): the same stratified points from the
//! same jitters, the same frame about the axis and the same directions in the cone.

use glam::Vec3;
use penumbra_reference::{Cone, Rng, stratified_with};

use crate::gpu;

const TEST: &str = r#"
struct Case {
    axis_sin: vec4<f32>,
    jitter: vec4<f32>,
    index: vec4<u32>,
};
@group(0) @binding(0) var<storage, read> cases: array<Case>;
@group(0) @binding(1) var<storage, read_write> out: array<vec4<f32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= arrayLength(&cases) {
        return;
    }
    let c = cases[id.x];
    let uv = stratified_with(c.index.x, c.index.y, c.jitter.xy);
    let frame = orthonormal(c.axis_sin.xyz);
    let d = cone_direction(frame, cone_cos_max(c.axis_sin.w), uv);
    out[id.x * 4u] = vec4<f32>(uv, cone_cos_max(c.axis_sin.w), 0.0);
    out[id.x * 4u + 1u] = vec4<f32>(frame[0], 0.0);
    out[id.x * 4u + 2u] = vec4<f32>(frame[1], 0.0);
    out[id.x * 4u + 3u] = vec4<f32>(d, 0.0);
}
"#;

/// Axes: the poles, the axes' mixes, one with z = -0.0 (where the frame's sign flips: a
/// `z >= 0` test would give the other frame), the pillars' sun, and seeded random ones.
fn axes() -> Vec<Vec3> {
    let mut v = vec![
        Vec3::Z,
        Vec3::NEG_Z,
        Vec3::X,
        Vec3::new(0.6, 0.8, -0.0),
        Vec3::new(0.6, 0.8, 0.0),
        Vec3::new(0.55, 0.55, 0.35).normalize(),
    ];
    let mut rng = Rng::new(11);
    while v.len() < 24 {
        let p = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
        if p.length() > 0.1 && p.length() < 1.0 {
            v.push(p.normalize());
        }
    }
    v
}

/// One sample to draw: the cone's axis and sin, the two jitters, sample `i` of `n`.
type Case = (Vec3, f32, (f32, f32), u32, u32);

#[test]
fn the_gpu_draws_the_emitter_samples_the_reference_draws() {
    let gpu = gpu();
    // sin of the half-angle: the pillars' 0.27° sun, then wider cones up to a near hemisphere.
    let sines = [0.27f32.to_radians().sin(), 0.1, 0.5, 0.99];
    let counts = [1u32, 7, 16, 64];
    let mut rng = Rng::new(5);
    let mut cases: Vec<Case> = Vec::new();
    for axis in axes() {
        for &s in &sines {
            for &n in &counts {
                for i in [0, n / 2, n - 1] {
                    cases.push((axis, s, (rng.next_f32(), rng.next_f32()), i, n));
                }
            }
        }
    }
    let mut words: Vec<u32> = Vec::new();
    for &(axis, s, (j0, j1), i, n) in &cases {
        for f in [axis.x, axis.y, axis.z, s, j0, j1, 0.0, 0.0] {
            words.push(f.to_bits());
        }
        words.extend([i, n, 0, 0]);
    }
    let input = gpu.create_buffer_init(
        "emitter cases",
        bytemuck::cast_slice(&words),
        wgpu::BufferUsages::STORAGE,
    );
    let size = (cases.len() * 4 * 16) as u64;
    let output = gpu.create_buffer(&wgpu::BufferDescriptor {
        label: Some("emitter samples"),
        size,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let read = gpu.create_buffer(&wgpu::BufferDescriptor {
        label: Some("emitter read-back"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let module = gpu.shader(
        "emitter test",
        &format!("{}\n{TEST}", penumbra_render::shaders::EMITTER),
    );
    let pipeline = gpu.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("emitter test"),
        layout: None,
        module: &module,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    });
    let group = gpu.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("emitter test"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: input.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: output.as_entire_binding(),
            },
        ],
    });
    let mut enc = gpu.device.create_command_encoder(&Default::default());
    {
        let mut pass = enc.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &group, &[]);
        pass.dispatch_workgroups((cases.len() as u32).div_ceil(64), 1, 1);
    }
    enc.copy_buffer_to_buffer(&output, 0, &read, 0, size);
    gpu.queue.submit([enc.finish()]);
    let bytes = gpu.read_buffer(&read).expect("read-back");
    let got: &[f32] = bytemuck::cast_slice(&bytes);
    let v3 = |k: usize| Vec3::new(got[k], got[k + 1], got[k + 2]);
    // The GPU's division, square root, sin and cos are not correctly rounded (WGSL allows a
    // few ULPs), so equal means within a few ULPs of 1: 2e-6 on the unit square's points and
    // the frame; on the directions 1e-5, or 1 % of the cone's sin θmax where that is more
    // (in a 0.27° sun's cone sin θ = √(1 − cos²θ) cancels nearly every bit of cos θ: one ULP
    // of cos θmax moves a direction by ~1e-5). A wrong convention (another frame, another
    // stratum, cos θ uniform in another range) moves a direction across the cone, by up to
    // 2 sin θmax, and the points and frames by 0.01 or more.
    let mut worst = (0.0f32, 0.0f32);
    for (c, &(axis, s, j, i, n)) in cases.iter().enumerate() {
        let base = c * 16;
        let uv = stratified_with(i, n, j);
        let cone = Cone::new(axis, s);
        let dir = cone.direction(uv);
        let e_uv = (got[base] - uv.0).abs().max((got[base + 1] - uv.1).abs());
        let e_cos = (got[base + 2] - cone.cos_max).abs();
        let e_frame = (v3(base + 4) - cone.tangent)
            .abs()
            .max_element()
            .max((v3(base + 8) - cone.bitangent).abs().max_element());
        let e_dir = (v3(base + 12) - dir).abs().max_element();
        assert!(
            e_uv <= 2e-6 && e_cos <= 2e-6 && e_frame <= 2e-6,
            "case {c} (axis {axis}, sin {s}, sample {i} of {n}): uv off by {e_uv}, cos_max by {e_cos}, frame by {e_frame}"
        );
        assert!(
            e_dir <= (0.01 * s).max(1e-5),
            "case {c} (axis {axis}, sin {s}, sample {i} of {n}): direction {} against {dir}",
            v3(base + 12)
        );
        worst = (worst.0.max(e_uv.max(e_frame)), worst.1.max(e_dir));
    }
    eprintln!(
        "{} emitter samples: points and frames within {:e}, directions within {:e}",
        cases.len(),
        worst.0,
        worst.1
    );
}
