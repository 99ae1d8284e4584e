use penumbra_render::*;
use std::time::Instant;
fn main() {
    let gpu = Gpu::new().unwrap();
    let scene = penumbra_scene::load_scene("pillars").unwrap();
    let mut r = Renderer::new(&gpu);
    let sg = SceneGpu::new(&gpu, &scene);
    let info = find_technique(std::env::args().nth(1).as_deref().unwrap_or("cascaded")).unwrap();
    let mut t = info.build(&gpu, &r.layouts, &info.params_from(&[]).unwrap()).unwrap();
    for (name, req) in [("timed", FrameRequest::TIMED), ("vis", FrameRequest{read: Read::Visibility, timings: true, reuse_gbuffer: false}), ("surf", FrameRequest{read: Read::Surfaces, timings: true, reuse_gbuffer: false}), ("all", FrameRequest::EVERYTHING), ("vis-reuse", FrameRequest{read: Read::Visibility, timings: true, reuse_gbuffer: true})] {
        let mut view = View::of_scene(&scene, 640, 360);
        r.render(&gpu, &sg, &view, t.as_mut(), &req).unwrap();
        let s = Instant::now();
        let mut g = 0.0;
        for k in 0..10 { 
            if name != "vis-reuse" { view.camera.position_ws.x += 0.001 * (k as f32); }
            let f = r.render(&gpu, &sg, &view, t.as_mut(), &req).unwrap(); g += f.frame_gpu_ms.unwrap_or(0.0); }
        println!("{name}: {:.1} ms/frame wall, {:.1} gpu", s.elapsed().as_secs_f64() * 100.0, g / 10.0);
        let f = r.render(&gpu, &sg, &view, t.as_mut(), &req).unwrap();
        println!("   {:?}", f.stages.iter().map(|s| (s.name.clone(), (s.gpu_ms.unwrap_or(0.0)*10.0).round()/10.0)).collect::<Vec<_>>());
    }
}
#[allow(dead_code)]
fn unused() {}
