//! Times the light-field solve of a scene (default: the built-in default scene):
//! `cargo run --release -p undersea-render --example light_field_time -- [--set KEY=VALUE …]`.
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let sets: Vec<String> = args.chunks(2).filter(|c| c[0] == "--set").map(|c| c[1].clone()).collect();
    let scene = undersea_scene::load_scene(None, &sets).expect("scene");
    let frame = undersea_render::frame::Frame::new(&scene, u32::MAX).expect("frame");
    let t = std::time::Instant::now();
    let table = undersea_render::light_field::LightFieldTable::build(&scene, &frame).expect("light field");
    println!(
        "light field: {} bands × {} depths (step {:.2} m), solved and tabulated in {:.2} s on {} threads",
        table.band_count,
        table.depth_count,
        table.depth_step_m,
        t.elapsed().as_secs_f64(),
        rayon::current_num_threads()
    );
}
