//! CI's subset of the light-field grid of `undersea evaluate` (four cases, one
//! per view, the other settings varied along the diagonal): the real-time image
//! against the reference within issue 14's bars, widened by the reference's own
//! Monte Carlo error at CI's sample count.

use undersea_render::renderer::Renderer;
use undersea_render::GpuContext;

#[test]
fn the_ci_subset_of_the_light_field_grid_meets_the_bars() {
    let ctx = match pollster::block_on(GpuContext::new_headless()) {
        Ok(c) => c,
        Err(e) if std::env::var_os("CI").is_none() => return eprintln!("skipping GPU test: {e}"),
        Err(e) => panic!("CI must have a GPU adapter: {e}"),
    };
    let renderer = Renderer::new(ctx);
    let cases = undersea::evaluate_grid::cases(true);
    assert_eq!(cases.len(), 4);
    assert_eq!(undersea::evaluate_grid::cases(false).len(), 288);
    let mut out = Vec::new();
    let results = undersea::evaluate_grid::run(&renderer, &cases, 24, 15, 512, 512, &mut out).unwrap();
    eprintln!("{}", String::from_utf8_lossy(&out));
    for r in &results {
        // The bars, widened by three times the reference's own Monte Carlo error
        // (measured in the run, the standard error of its batches' mean): in turbid
        // water the reference's sun NEE through the forward peak is noisy (2–15% at
        // the full grid's 32×18 × 1024 spp, docs/EVALUATION.md), and CI's samples are
        // fewer (and not refined).
        // A gross error still fails (the deep turbid march's 0.45 would).
        let k = 3.0 * r.mc_error;
        let ok = (r.ratio - 1.0).abs() <= 0.05 + k && r.thirds.iter().all(|t| (t - 1.0).abs() <= 0.08 + k) && r.mean_colour_de <= 1.5 + 50.0 * k;
        assert!(ok, "{}: ratio {:.3}, thirds {:?}, ΔE {:.2}, reference MC error {:.1}%", r.case.name(), r.ratio, r.thirds, r.mean_colour_de, 100.0 * r.mc_error);
    }
}
