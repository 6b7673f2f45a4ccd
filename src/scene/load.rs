//! Reading and writing a scene: from TOML text, by built-in name or file path, with
//! `KEY=VALUE` overrides (and the refusal of `sph.neighbors` in density mode), and back
//! to TOML text.

use std::path::Path;

use super::builtin::BUILT_IN;
use super::error::{invalid, SceneError};
use super::settings::SmoothingKind;
use super::Scene;

impl Scene {
    /// Parses and validates a scene from TOML text; `origin` names it in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<Scene, SceneError> {
        let scene: Scene = toml::from_str(text).map_err(|e| SceneError::Parse {
            origin: origin.to_string(),
            message: e.to_string(),
        })?;
        scene.validate()?;
        Ok(scene)
    }

    /// A built-in scene by name, or a scene file by path.
    pub fn load(name_or_path: &str) -> Result<Scene, SceneError> {
        if let Some((name, text)) = BUILT_IN.iter().find(|(name, _)| *name == name_or_path) {
            return Scene::from_toml(text, &format!("built-in `{name}`"));
        }
        let path = Path::new(name_or_path);
        if !path.exists() {
            return Err(SceneError::Unknown(name_or_path.to_string()));
        }
        let text = crate::input::read_to_string(path).map_err(|source| SceneError::Read {
            path: path.display().to_string(),
            source,
        })?;
        let mut scene = Scene::from_toml(&text, &path.display().to_string())?;
        // `initial` is relative to the scene file's folder.
        if let Some(initial) = scene.initial.as_mut() {
            let folder = path.parent().unwrap_or(Path::new(""));
            *initial = folder.join(&*initial).display().to_string();
        }
        Ok(scene)
    }

    /// An explicit setting `k` of `sph.neighbors` is an error in density mode, where it
    /// would have no effect ([`SphSettings::neighbors`]).
    ///
    /// [`SphSettings::neighbors`]: super::settings::SphSettings::neighbors
    pub fn refuse_neighbors_in_density_mode(
        &self,
        k: impl std::fmt::Display,
    ) -> Result<(), SceneError> {
        match self.sph.smoothing {
            SmoothingKind::Neighbors => Ok(()),
            SmoothingKind::Density => Err(invalid(
                "sph.neighbors",
                k,
                "has no effect with sph.smoothing = \"density\" (h = eta m / rho): set sph.eta",
            )),
        }
    }

    /// The scene with `KEY=VALUE` overrides applied, such as `sph.neighbors=8` or
    /// `left.density=2`, then validated. A value is read as TOML (number, boolean,
    /// quoted string), or as a bare string (`sph.finder=sort`) when it is not TOML.
    pub fn with_overrides<S: AsRef<str>>(&self, overrides: &[S]) -> Result<Scene, SceneError> {
        let mut table = toml::Table::try_from(self).map_err(|e| SceneError::Parse {
            origin: "scene".to_string(),
            message: e.to_string(),
        })?;
        for item in overrides {
            let item = item.as_ref();
            let Some((key, raw)) = item.split_once('=') else {
                return Err(invalid(
                    "--set",
                    item,
                    "must be KEY=VALUE, e.g. sph.neighbors=8",
                ));
            };
            let (key, raw) = (key.trim(), raw.trim());
            let value = toml::from_str::<toml::Table>(&format!("value = {raw}"))
                .ok()
                .and_then(|mut t| t.remove("value"))
                .unwrap_or_else(|| toml::Value::String(raw.to_string()));
            let mut path: Vec<&str> = key.split('.').collect();
            let Some(last) = path.pop().filter(|k| !k.is_empty()) else {
                return Err(invalid("--set", item, "the key must not be empty"));
            };
            let mut target = &mut table;
            for part in path {
                target = target
                    .entry(part.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                    .as_table_mut()
                    .ok_or_else(|| invalid(key, raw, &format!("`{part}` is not a table")))?;
            }
            target.insert(last.to_string(), value);
        }
        let origin = format!("`{}` with overrides", self.name);
        let text = toml::to_string(&table).map_err(|e| SceneError::Parse {
            origin: origin.clone(),
            message: e.to_string(),
        })?;
        let scene = Scene::from_toml(&text, &origin)?;
        for item in overrides {
            if let Some(("sph.neighbors", raw)) = item
                .as_ref()
                .split_once('=')
                .map(|(key, raw)| (key.trim(), raw.trim()))
            {
                scene.refuse_neighbors_in_density_mode(raw)?;
            }
        }
        Ok(scene)
    }

    /// The built-in seed scene (`sod`).
    pub fn seed() -> Scene {
        // The built-in text is part of the binary and covered by a test.
        Scene::load("sod").unwrap_or_else(|e| unreachable!("built-in seed scene is invalid: {e}"))
    }

    /// The scene as TOML text (recorded in every snapshot).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| unreachable!("a scene always serialises: {e}"))
    }
}
