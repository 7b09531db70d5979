fn main() {
    // Headless commands must not touch the windowing system: Mesa's Vulkan
    // device-selection layer would connect to Wayland and X to find the
    // compositor's GPU (printing "XDG_RUNTIME_DIR is invalid" on a server).
    // Only the viewer opens a window. Set before any thread starts.
    let viewer = std::env::args_os().nth(1).is_some_and(|a| a == "view");
    if !viewer && std::env::var_os("NODEVICE_SELECT").is_none() {
        std::env::set_var("NODEVICE_SELECT", "1");
    }
    let mut out = std::io::stdout().lock();
    let mut err = std::io::stderr().lock();
    let code = undersea::cli::run(std::env::args_os(), &mut out, &mut err);
    std::process::exit(code);
}
