//! The profiler panel: per-pass GPU times (timestamp queries, or a note when
//! the adapter has none), the CPU frame time, and a frame-time graph over the
//! last seconds.

use std::collections::VecDeque;

/// Seconds of history in the graph.
pub const HISTORY_S: f64 = 5.0;

#[derive(Default)]
pub struct Profiler {
    /// (time since start [s], CPU frame time [ms], summed GPU time [ms])
    frames: VecDeque<(f64, f64, f64)>,
    last_passes: Vec<(&'static str, f64)>,
    last_cpu: Vec<(&'static str, f64)>,
}

impl Profiler {
    /// One frame: CPU stages [ms] (their sum is the CPU frame time) and GPU passes [ms].
    pub fn record(&mut self, now_s: f64, cpu: &[(&'static str, f64)], passes: &[(&'static str, f64)]) {
        let cpu_ms: f64 = cpu.iter().map(|c| c.1).sum();
        self.last_cpu = cpu.to_vec();
        let gpu: f64 = passes.iter().map(|p| p.1).sum();
        self.frames.push_back((now_s, cpu_ms, gpu));
        while self.frames.front().is_some_and(|f| now_s - f.0 > HISTORY_S) {
            self.frames.pop_front();
        }
        self.last_passes = passes.to_vec();
    }

    /// The last frame's CPU stages and GPU passes, as one line.
    pub fn summary(&self) -> String {
        let f = |v: &[(&'static str, f64)]| v.iter().map(|(n, ms)| format!("{n} {ms:.1} ms")).collect::<Vec<_>>().join(", ");
        format!("CPU: {}; GPU: {}", f(&self.last_cpu), f(&self.last_passes))
    }

    /// Frames per second over the history.
    pub fn fps(&self) -> f64 {
        match (self.frames.front(), self.frames.back()) {
            (Some(a), Some(b)) if b.0 > a.0 => (self.frames.len() - 1) as f64 / (b.0 - a.0),
            _ => 0.0,
        }
    }

    pub fn ui(&self, ui: &mut egui::Ui, timestamps: bool) {
        let last = self.frames.back().copied().unwrap_or_default();
        if self.last_passes.is_empty() {
            ui.label(format!("{:.1} fps, CPU frame {:.1} ms, GPU idle (the image has converged)", self.fps(), last.1));
        } else {
            ui.label(format!("{:.1} fps, CPU frame {:.1} ms, GPU {:.1} ms", self.fps(), last.1, last.2));
        }
        if !timestamps {
            ui.label("this adapter has no timestamp queries: GPU pass times unavailable");
        }
        timing_table(ui, "GPU passes (timestamps)", &self.last_passes);
        timing_table(ui, "CPU stages", &self.last_cpu);
        let (rect, _) = ui.allocate_exact_size(egui::vec2(ui.available_width().min(300.0), 80.0), egui::Sense::hover());
        let painter = ui.painter_at(rect);
        painter.rect_stroke(rect, 0.0, egui::Stroke::new(1.0, egui::Color32::GRAY), egui::StrokeKind::Inside);
        let max = self.frames.iter().map(|f| f.1.max(f.2)).fold(1.0f64, f64::max);
        let now = last.0;
        let point = |t: f64, ms: f64| egui::pos2(rect.right() - ((now - t) / HISTORY_S) as f32 * rect.width(), rect.bottom() - (ms / max) as f32 * rect.height());
        let cpu: Vec<egui::Pos2> = self.frames.iter().map(|f| point(f.0, f.1)).collect();
        let gpu: Vec<egui::Pos2> = self.frames.iter().map(|f| point(f.0, f.2)).collect();
        painter.add(egui::Shape::line(cpu, egui::Stroke::new(1.5, egui::Color32::from_rgb(255, 170, 60))));
        painter.add(egui::Shape::line(gpu, egui::Stroke::new(1.5, egui::Color32::from_rgb(90, 200, 255))));
        painter.text(rect.left_top() + egui::vec2(2.0, 2.0), egui::Align2::LEFT_TOP, format!("{max:.0} ms"), egui::FontId::monospace(10.0), egui::Color32::GRAY);
        ui.horizontal(|ui| {
            ui.colored_label(egui::Color32::from_rgb(255, 170, 60), "CPU frame");
            ui.colored_label(egui::Color32::from_rgb(90, 200, 255), "GPU passes");
            ui.label(format!("last {HISTORY_S:.0} s"));
        });
    }
}

/// A titled two-column table of (name, milliseconds).
fn timing_table(ui: &mut egui::Ui, title: &str, rows: &[(&'static str, f64)]) {
    ui.label(title);
    egui::Grid::new(title).striped(true).show(ui, |ui| {
        for (name, ms) in rows {
            ui.label(*name);
            ui.label(format!("{ms:8.2} ms"));
            ui.end_row();
        }
    });
}

#[cfg(test)]
mod tests {
    #[test]
    fn history_keeps_the_last_seconds_and_counts_fps() {
        let mut p = super::Profiler::default();
        for i in 0..100 {
            p.record(i as f64 * 0.1, &[("gui", 4.0), ("render", 6.0)], &[("water", 5.0)]);
        }
        // 10 s at 10 fps: only the last 5 s remain.
        assert!(p.frames.len() <= 51 && p.frames.len() >= 50, "{}", p.frames.len());
        assert!((p.fps() - 10.0).abs() < 1e-9);
        assert_eq!(p.frames.back().unwrap().1, 10.0, "the CPU frame time is the sum of the stages");
    }
}
