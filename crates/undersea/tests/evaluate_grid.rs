//! CI's subset of the light-field grid of `undersea evaluate` (four cases, one
//! per view, the other settings varied along the diagonal): the real-time image
//! against the reference within issue 14's bars.

use undersea_render::renderer::Renderer;
use undersea_render::GpuContext;

#[test]
fn the_ci_subset_of_the_light_field_grid_meets_the_bars() {
    let ctx = match GpuContext::new_headless() {
        Ok(c) => c,
        Err(e) if std::env::var_os("CI").is_none() => return eprintln!("skipping GPU test: {e}"),
        Err(e) => panic!("CI must have a GPU adapter: {e}"),
    };
    let renderer = Renderer::new(ctx);
    let cases = undersea::evaluate_grid::cases(true);
    assert_eq!(cases.len(), 4);
    assert_eq!(undersea::evaluate_grid::cases(false).len(), 288);
    let mut out = Vec::new();
    let results = undersea::evaluate_grid::run(&renderer, &cases, 24, 15, 256, &mut out).unwrap();
    eprintln!("{}", String::from_utf8_lossy(&out));
    for r in &results {
        // At 24×15 and 256 spp the reference's noise in a third of the rows is ≈ 1%.
        assert!(r.met(), "{}: ratio {:.3}, thirds {:?}, ΔE {:.2}", r.case.name(), r.ratio, r.thirds, r.mean_colour_de);
    }
}
