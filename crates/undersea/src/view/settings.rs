//! The settings panel: every field of the scene, generated from its serde
//! form (so a new setting appears without GUI code), each edit applied with
//! the same `KEY=VALUE` rule as `--set` and validated like a scene file; an
//! invalid value is refused with the validator's message (field and range).

use undersea_scene::doc::KEY_DOCS;
use undersea_scene::scene::apply_set;
use undersea_scene::Scene;

/// Choices offered for string fields that name one of a fixed set.
fn choices(path: &str) -> Option<Vec<&'static str>> {
    match path {
        "water.optics.preset" => Some(undersea_optics::presets::PRESETS.iter().map(|p| p.name).collect()),
        "sky.model" => Some(vec!["preetham", "uniform", "none"]),
        "camera.housing.port" => Some(vec!["none", "flat", "dome"]),
        "lights.kind" => Some(vec!["point", "spot"]),
        "lights.mount" => Some(vec!["rig", "world"]),
        "lights.spectrum" => Some(vec!["blackbody", "led-b1", "led-b2", "led-b3", "led-b4", "led-b5", "led-bh1", "led-rgb1", "led-v1", "led-v2"]),
        "camera.sensor.response" => Some(vec!["cie-xyz", "canon-5d-mark-ii", "nikon-d5100", "point-grey-grasshopper2"]),
        "sky.spectrum" => Some(vec!["d65", "flat"]),
        "terrain.kind" => Some(vec!["flat", "sdf", "heightmap"]),
        "render.tonemap" => Some(undersea_scene::scene::Tonemap::ALL.iter().map(|t| t.name()).collect()),
        "water.optics.phytoplankton" => Some(vec!["morel", "bricaud"]),
        "water.optics.particle_phase" => Some(vec!["petzold", "henyey-greenstein"]),
        "water.surface.spectrum" => Some(vec!["phillips", "jonswap"]),
        "water.surface.jonswap_alpha" => Some(vec!["growth-law", "hasselmann-regression"]),
        _ => None,
    }
}

fn doc(path: &str) -> Option<&'static str> {
    let path = key_path(path);
    KEY_DOCS.iter().find(|(k, _)| *k == path).map(|(_, d)| *d)
}

/// A field's key path without list indices (`lights.1.kind` → `lights.kind`), as the docs and choices name it.
fn key_path(path: &str) -> String {
    path.split('.').filter(|p| p.parse::<usize>().is_err()).collect::<Vec<_>>().join(".")
}

/// The `--set` assignment that appends a default entry to the list `key` (add) or drops its last.
fn list_assignment(key: &str, items: &[toml::Value], add: bool) -> String {
    let mut out = items.to_vec();
    if add {
        out.push(toml::Value::Table(toml::Table::new()));
    } else {
        out.pop();
    }
    format!("{key}={}", toml::Value::Array(out))
}

/// A list of tables (`[[lights]]`): each entry's fields, and buttons to add or remove one.
fn list_ui(ui: &mut egui::Ui, key: &str, items: &[toml::Value], change: &mut Option<String>) {
    egui::CollapsingHeader::new(format!("{key} ({})", items.len())).id_salt(key).show(ui, |ui| {
        for (i, item) in items.iter().enumerate() {
            if let toml::Value::Table(t) = item {
                let path = format!("{key}.{i}");
                egui::CollapsingHeader::new(format!("{key} {i}")).id_salt(&path).show(ui, |ui| table_ui(ui, &path, t, change));
            }
        }
        ui.horizontal(|ui| {
            if ui.button("add").clicked() {
                *change = Some(list_assignment(key, items, true));
            }
            if !items.is_empty() && ui.button("remove the last").clicked() {
                *change = Some(list_assignment(key, items, false));
            }
        });
    });
}

/// Draws the editor for `scene`; returns the edited scene when an edit was
/// valid, and sets `error` to the validator's message when it was not.
pub fn edit(ui: &mut egui::Ui, scene: &Scene, error: &mut Option<String>) -> Option<Scene> {
    let table: toml::Table = match toml::from_str(&scene.to_toml()) {
        Ok(t) => t,
        Err(e) => {
            ui.colored_label(egui::Color32::RED, format!("cannot show the scene: {e}"));
            return None;
        }
    };
    let mut change: Option<String> = None;
    for (key, value) in &table {
        match value {
            toml::Value::Table(t) => {
                egui::CollapsingHeader::new(key.as_str()).id_salt(key).show(ui, |ui| table_ui(ui, key, t, &mut change));
            }
            toml::Value::Array(items) if !items.is_empty() && items.iter().all(toml::Value::is_table) => list_ui(ui, key, items, &mut change),
            _ => leaf_ui(ui, key, key, value, &mut change),
        }
    }
    // An empty list is not in the TOML: offer to add the first light.
    if !table.contains_key("lights") {
        list_ui(ui, "lights", &[], &mut change);
    }
    let assignment = change?;
    let mut edited = table;
    let result = apply_set(&mut edited, &assignment).map_err(|e| e.to_string()).and_then(|_| {
        let s: Scene = toml::Value::Table(edited).try_into().map_err(|e: toml::de::Error| e.to_string())?;
        s.validate().map_err(|e| e.to_string())?;
        Ok(s)
    });
    match result {
        Ok(s) => {
            *error = None;
            Some(s)
        }
        Err(e) => {
            *error = Some(format!("{assignment}: {e}"));
            None
        }
    }
}

fn table_ui(ui: &mut egui::Ui, prefix: &str, table: &toml::Table, change: &mut Option<String>) {
    for (key, value) in table {
        let path = format!("{prefix}.{key}");
        match value {
            toml::Value::Table(t) => {
                egui::CollapsingHeader::new(key.as_str()).id_salt(&path).show(ui, |ui| table_ui(ui, &path, t, change));
            }
            v => leaf_ui(ui, key, &path, v, change),
        }
    }
}

/// One field: a widget by type; an edit becomes `path=VALUE` (TOML).
fn leaf_ui(ui: &mut egui::Ui, label: &str, path: &str, value: &toml::Value, change: &mut Option<String>) {
    ui.horizontal(|ui| {
        let r = ui.label(label);
        if let Some(d) = doc(path) {
            r.on_hover_text(d);
        }
        if let Some(v) = value_ui(ui, path, value) {
            *change = Some(format!("{path}={v}"));
        }
    });
}

fn value_ui(ui: &mut egui::Ui, path: &str, value: &toml::Value) -> Option<toml::Value> {
    match value {
        toml::Value::Boolean(b) => {
            let mut v = *b;
            ui.checkbox(&mut v, "").changed().then_some(toml::Value::Boolean(v))
        }
        toml::Value::Integer(i) => {
            let mut v = *i;
            ui.add(egui::DragValue::new(&mut v)).changed().then_some(toml::Value::Integer(v))
        }
        toml::Value::Float(f) => {
            let mut v = *f;
            let speed = (v.abs() * 0.01).max(1e-3);
            ui.add(egui::DragValue::new(&mut v).speed(speed).max_decimals(4)).changed().then_some(toml::Value::Float(v))
        }
        toml::Value::String(s) => {
            let mut v = s.clone();
            let changed = match choices(&key_path(path)) {
                Some(options) => {
                    let mut picked = false;
                    egui::ComboBox::from_id_salt(path).selected_text(v.clone()).show_ui(ui, |ui| {
                        for o in options {
                            picked |= ui.selectable_value(&mut v, o.to_string(), o).changed();
                        }
                    });
                    picked
                }
                None => ui.add(egui::TextEdit::singleline(&mut v).desired_width(120.0)).lost_focus() && v != *s,
            };
            changed.then_some(toml::Value::String(v))
        }
        toml::Value::Array(items) => {
            let mut out = items.clone();
            let mut changed = false;
            for (k, item) in items.iter().enumerate() {
                if let Some(v) = value_ui(ui, path, item) {
                    out[k] = v;
                    changed = true;
                }
            }
            changed.then_some(toml::Value::Array(out))
        }
        other => {
            ui.label(other.to_string());
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn list_entries_are_edited_with_the_set_rule() {
        assert_eq!(key_path("lights.1.kind"), "lights.kind");
        assert!(doc("lights.0.luminous_flux_lm").is_some());
        assert!(choices(&key_path("lights.2.spectrum")).unwrap().contains(&"led-b4"));
        // Adding a light to a scene without one, then editing and removing it.
        let mut table: toml::Table = toml::from_str(&Scene::default().to_toml()).unwrap();
        apply_set(&mut table, &list_assignment("lights", &[], true)).unwrap();
        let s: Scene = toml::Value::Table(table.clone()).try_into().unwrap();
        assert_eq!(s.lights.len(), 1);
        s.validate().unwrap();
        apply_set(&mut table, "lights.0.luminous_flux_lm=1234").unwrap();
        let items = table["lights"].as_array().unwrap().clone();
        let s: Scene = toml::Value::Table(table.clone()).try_into().unwrap();
        assert_eq!(s.lights[0].luminous_flux_lm, 1234.0);
        apply_set(&mut table, &list_assignment("lights", &items, false)).unwrap();
        let s: Scene = toml::Value::Table(table).try_into().unwrap();
        assert!(s.lights.is_empty());
        // The panel draws a scene with lights without a window.
        let ctx = egui::Context::default();
        let mut with = Scene::default();
        with.lights.push(Default::default());
        let mut error = None;
        let mut out = ctx.run_ui(Default::default(), |ui| {
            let _ = edit(ui, &with, &mut error);
        });
        out.textures_delta.clear();
        assert!(error.is_none());
    }
}
