//! The Rerun recording: owns the `RecordingStream` and the entity paths.
//! The engine and diagnostics hand it plain data; nothing else touches rerun.

use std::path::Path;

/// Annotation class ids (match [`crate::engine::particles::species`]).
pub const CLASSES: [(u16, &str, [u8; 3]); 5] = [
    (0, "flow", [90, 140, 220]),
    (1, "intruder", [230, 60, 40]),
    (2, "large", [240, 170, 40]),
    (3, "small", [80, 190, 120]),
    (4, "wall", [150, 150, 150]),
];

/// Errors of the recording.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("recording: {0}")]
    Rerun(String),
}

fn err(e: impl std::fmt::Display) -> RecordError {
    RecordError::Rerun(e.to_string())
}

/// A recording written to an `.rrd` file.
pub struct Recorder {
    rec: rerun::RecordingStream,
}

impl Recorder {
    /// Creates `path` with the given recording id; wall-clock time is disabled
    /// so the same run gives the same contents.
    pub fn create(path: &Path, recording_id: &str) -> Result<Self, RecordError> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(err)?;
        }
        let rec = rerun::RecordingStreamBuilder::new("granular_sandbox")
            .recording_id(recording_id)
            .save(path)
            .map_err(err)?;
        rec.set_log_time_enabled(false);
        let recorder = Self { rec };
        recorder.log_static_annotations()?;
        Ok(recorder)
    }

    fn log_static_annotations(&self) -> Result<(), RecordError> {
        let ctx =
            rerun::AnnotationContext::new(CLASSES.iter().map(|(id, name, rgb)| {
                (*id, *name, rerun::Rgba32::from_rgb(rgb[0], rgb[1], rgb[2]))
            }));
        self.rec.log_static("/", &ctx).map_err(err)
    }

    /// The resolved scenario (TOML) and the derived quantities, static.
    pub fn log_scenario(
        &self,
        toml_text: &str,
        derived: &[(&str, f64)],
    ) -> Result<(), RecordError> {
        let mut text = String::from("# Derived quantities\n\n");
        for (name, value) in derived {
            text.push_str(&format!("- {name} = {value:.6e}\n"));
        }
        self.rec
            .log_static(
                "/scenario",
                &rerun::TextDocument::new(format!("```toml\n{toml_text}```"))
                    .with_media_type(rerun::MediaType::markdown()),
            )
            .map_err(err)?;
        self.rec
            .log_static(
                "/scenario/derived",
                &rerun::TextDocument::new(text).with_media_type(rerun::MediaType::markdown()),
            )
            .map_err(err)
    }

    /// The cell outline, static.
    pub fn log_cell(&self, lo: [f64; 3], hi: [f64; 3]) -> Result<(), RecordError> {
        let centre = [
            (lo[0] + hi[0]) * 0.5,
            (lo[1] + hi[1]) * 0.5,
            (lo[2] + hi[2]) * 0.5,
        ];
        let half = [
            (hi[0] - lo[0]) * 0.5,
            (hi[1] - lo[1]) * 0.5,
            (hi[2] - lo[2]) * 0.5,
        ];
        let f = |v: [f64; 3]| [v[0] as f32, v[1] as f32, v[2] as f32];
        self.rec
            .log_static(
                "/world/cell",
                &rerun::Boxes3D::from_centers_and_half_sizes([f(centre)], [f(half)]),
            )
            .map_err(err)
    }

    /// Sets the `step` and `sim_time` timelines for what follows.
    pub fn set_time(&self, step: u64, sim_time: f64) {
        self.rec.set_time_sequence("step", step as i64);
        self.rec.set_duration_secs("sim_time", sim_time);
    }

    /// Spheres as points with radii and class ids.
    pub fn log_spheres(
        &self,
        entity: &str,
        positions: &[[f32; 3]],
        radii: &[f32],
        class_ids: &[u16],
    ) -> Result<(), RecordError> {
        self.rec
            .log(
                entity,
                &rerun::Points3D::new(positions.iter().copied())
                    .with_radii(radii.iter().copied())
                    .with_class_ids(class_ids.iter().copied()),
            )
            .map_err(err)
    }

    /// One scalar sample at the current time.
    pub fn log_scalar(&self, entity: &str, value: f64) -> Result<(), RecordError> {
        self.rec
            .log(entity, &rerun::Scalars::single(value))
            .map_err(err)
    }

    /// A text log line.
    pub fn log_text(&self, level: &str, text: &str) -> Result<(), RecordError> {
        self.rec
            .log("/log", &rerun::TextLog::new(text).with_level(level))
            .map_err(err)
    }

    /// Flushes everything to disk.
    pub fn flush(&self) -> Result<(), RecordError> {
        self.rec.flush_blocking().map_err(err)
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        let _ = self.rec.flush_blocking();
    }
}
