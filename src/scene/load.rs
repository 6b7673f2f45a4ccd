//! Reading and writing a scene: from TOML text, by built-in name or file path, with
//! `KEY=VALUE` overrides (and the refusal of `sph.neighbors` in density mode), and back
//! to TOML text.

use std::path::Path;

use super::builtin::BUILT_IN;
use super::error::{invalid, SceneError};
use super::schema;
use super::settings::SmoothingKind;
use super::Scene;

impl Scene {
    /// Parses and validates a scene from TOML text; `origin` names it in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<Scene, SceneError> {
        let table = text.parse::<toml::Table>().map_err(|e| SceneError::Parse {
            origin: origin.to_string(),
            message: e.to_string(),
        })?;
        Scene::from_table(table, origin)
    }

    /// A scene from its TOML table: every key and value checked ([`schema`]), then read
    /// and validated.
    fn from_table(mut table: toml::Table, origin: &str) -> Result<Scene, SceneError> {
        schema::check_table(&mut table, origin)?;
        let scene: Scene = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| SceneError::Parse {
                origin: origin.to_string(),
                message: e.message().trim().to_string(),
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

    /// The scene with `KEY=VALUE` overrides applied, such as `sph.neighbors=8`,
    /// `left.density=2` or `region.2.density=0.5` (the second region), then validated. A
    /// value is read as TOML (number, boolean, quoted string), or as a bare string
    /// (`sph.finder=sort`) when it is not TOML; a whole number may be written `1e4`. A
    /// key of another form of initial state than the scene's is refused.
    pub fn with_overrides<S: AsRef<str>>(&self, overrides: &[S]) -> Result<Scene, SceneError> {
        let mut table = toml::Table::try_from(self).map_err(|e| SceneError::Parse {
            origin: "scene".to_string(),
            message: e.to_string(),
        })?;
        for item in overrides {
            self.apply(&mut table, item.as_ref())?;
        }
        let origin = format!("`{}` with overrides", self.name);
        let scene = Scene::from_table(table, &origin)?;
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

    /// Applies one `KEY=VALUE` to the scene's `table`, checking the key and the value.
    fn apply(&self, table: &mut toml::Table, item: &str) -> Result<(), SceneError> {
        let Some((key, raw)) = item.split_once('=') else {
            return Err(invalid(
                "--set",
                item,
                "must be KEY=VALUE, e.g. sph.neighbors=8",
            ));
        };
        let (key, raw) = (key.trim(), raw.trim());
        let overriding = |problem: String| SceneError::Override {
            item: item.to_string(),
            problem,
        };
        let mut path: Vec<&str> = key.split('.').collect();
        let Some(last) = path.pop().filter(|k| !k.is_empty()) else {
            return Err(invalid("--set", item, "the key must not be empty"));
        };
        let dotted = match path.as_slice() {
            ["region", _] => format!("region.{last}"),
            _ => key.to_string(),
        };
        let known = schema::known(&dotted, &format!("`{item}`"))?;
        if let Some(problem) = self.form_conflict(&dotted) {
            return Err(overriding(problem));
        }
        // `region.N.KEY`: the N-th region (from 1).
        let region = match path.as_slice() {
            ["region", number] => Some(self.region_number(number).map_err(overriding)?),
            ["region"] => {
                return Err(overriding(format!(
                    "name the region by its number, region.N.{last} (N from 1; this scene \
                     has {})",
                    crate::counted(self.region.len(), "region")
                )))
            }
            _ => None,
        };
        let mut value = match (known.kind, crate::whole_number(raw)) {
            ("integer", Some(n)) if i64::try_from(n).is_ok() => toml::Value::Integer(n as i64),
            _ => toml::from_str::<toml::Table>(&format!("value = {raw}"))
                .ok()
                .and_then(|mut t| t.remove("value"))
                .unwrap_or_else(|| toml::Value::String(raw.to_string())),
        };
        schema::check_value(known, &mut value)?;
        let target = match region {
            Some(index) => table
                .get_mut("region")
                .and_then(|regions| regions.as_array_mut())
                .and_then(|regions| regions.get_mut(index))
                .and_then(|region| region.as_table_mut()),
            None => {
                let mut target = Some(&mut *table);
                for part in &path {
                    target = target.and_then(|t| {
                        t.entry(part.to_string())
                            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                            .as_table_mut()
                    });
                }
                target
            }
        };
        let target =
            target.ok_or_else(|| overriding(format!("`{}` is not a table", path.join("."))))?;
        target.insert(last.to_string(), value);
        Ok(())
    }

    /// The index of region `number` (counted from 1) of the scene, or why there is none.
    fn region_number(&self, number: &str) -> Result<usize, String> {
        let count = self.region.len();
        match number.parse::<usize>() {
            Ok(n) if (1..=count).contains(&n) => Ok(n - 1),
            _ => Err(format!(
                "region {number}: the scene has {}, numbered from 1{}",
                crate::counted(count, "region"),
                match count {
                    0 => String::new(),
                    n => format!(" to {n}"),
                }
            )),
        }
    }

    /// Why the key `dotted` (`wave.amplitude`) cannot be set on this scene: it belongs
    /// to another form of initial state ([`super::Profile`]); `None` if it can.
    fn form_conflict(&self, dotted: &str) -> Option<String> {
        let group = dotted.split('.').next().unwrap_or(dotted);
        let wanted = match group {
            "interface" | "left" | "right" => "a two-state scene (`interface`, `left`, `right`)",
            "region" => "a scene of `[[region]]` tables",
            "wave" => "a sound-wave scene (`[wave]`)",
            "initial" => "a scene whose particles come from an `initial` file",
            _ => return None,
        };
        let (form, keys) = match self.profile() {
            super::Profile::TwoStates { .. } => (
                "a two-state scene (`interface`, `left`, `right`)",
                ["interface", "left", "right"].as_slice(),
            ),
            super::Profile::Regions(_) => ("a scene of `[[region]]` tables", ["region"].as_slice()),
            super::Profile::Wave(_) => ("a sound-wave scene (`[wave]`)", ["wave"].as_slice()),
            super::Profile::File(_) => (
                "a scene whose particles come from an `initial` file",
                ["initial"].as_slice(),
            ),
        };
        (!keys.contains(&group)).then(|| {
            format!(
                "`{dotted}` is a key of {wanted}, but `{}` is {form}: a scene has one form \
                 of initial state; write a scene file of the other form instead (sph1d \
                 scenes --show NAME prints a built-in one)",
                self.name
            )
        })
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
