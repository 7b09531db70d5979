//! One slice of `undersea evaluate`'s light-field grid, at the full grid's settings
//! (32×18, 1024 spp refined to 8192 where the reference's error exceeds 2%):
//! the cases with the given sun zenith, e.g. the 96 at 30°:
//! `cargo run --release -p undersea --example light_field_grid_slice -- 30`.
//! Prints every case's figures and how many meet issue 14's bars.

use undersea_render::renderer::Renderer;
use undersea_render::GpuContext;

fn main() {
    let sun: f64 = std::env::args().nth(1).and_then(|a| a.parse().ok()).expect("the sun zenith [deg] of the slice, one of the grid's (0, 30, 60)");
    let cases: Vec<_> = undersea::evaluate_grid::cases(false).into_iter().filter(|c| c.sun_zenith_deg == sun).collect();
    assert!(!cases.is_empty(), "no grid case has the sun at {sun}°");
    let renderer = Renderer::new(pollster::block_on(GpuContext::new_headless()).expect("a GPU adapter (lavapipe will do)"));
    let start = std::time::Instant::now();
    let mut out = std::io::stdout();
    let results = undersea::evaluate_grid::run(&renderer, &cases, 32, 18, 1024, 8192, &mut out).expect("the grid's cases");
    let met = results.iter().filter(|r| r.met()).count();
    let worst = |f: &dyn Fn(&undersea::evaluate_grid::GridResult) -> f64| results.iter().map(f).fold(0.0, f64::max);
    println!(
        "sun {sun}°: {met} of {} cases meet all three bars; worst mean luminance {:.1}%, a third {:.1}%, ΔE {:.2}; {:.0} s",
        results.len(),
        100.0 * worst(&|r| (r.ratio - 1.0).abs()),
        100.0 * worst(&|r| r.thirds.iter().map(|t| (t - 1.0).abs()).fold(0.0, f64::max)),
        worst(&|r| r.mean_colour_de),
        start.elapsed().as_secs_f64()
    );
}
