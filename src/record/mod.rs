//! The Rerun recording: owns the `RecordingStream` and the entity layout.
//! The engine and diagnostics hand it plain data (slices of numbers,
//! strings); nothing outside this module touches rerun types.
//!
//! - [`layout`]: entity paths, timelines, scales (docs/recording.md);
//! - [`Recorder`]: writes a recording;
//! - [`reader`]: reads one back with rerun's own decoder;
//! - [`blueprint`]: the default viewer layout sent with it;
//! - [`trail`]: intruder trajectories split at the periodic faces.
//!
//! Identical runs give identical data: wall-clock `log_time` is off, row and
//! chunk ids are counted from a fixed origin ([`chunks`]), chunks are cut
//! every [`RecorderOptions::batch_frames`] frames rather than by a
//! timer, the blueprint ids are fixed ([`blueprint`]) and so is the
//! store-info id ([`sink`]). Every message is then byte-identical; only
//! rerun's RRD footer is not (see [`RecorderOptions::footer`]), nor data the
//! caller derives from the wall clock (the performance series, the wall time
//! in the end summary).

pub mod blueprint;
mod chunks;
pub mod layout;
pub mod reader;
mod sink;
pub mod trail;

pub use blueprint::UpAxis;
pub use trail::CellBounds;

use blueprint::{BlueprintInput, EntityKind};
use chunks::{FrameTime, IdSource, ScalarColumn};
use rerun::external::re_chunk_store::external::re_chunk::ChunkBuilder;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
pub use trail::Trail;

/// Annotation class ids (match [`crate::engine::particles::species`]).
pub const CLASSES: [(u16, &str, [u8; 3]); 5] = [
    (0, "flow", [90, 140, 220]),
    (1, "intruder", [230, 60, 40]),
    (2, "large", [240, 170, 40]),
    (3, "small", [80, 190, 120]),
    (4, "wall", [150, 150, 150]),
];

/// Class id of the intruder (path strips and force arrows are drawn in its colour).
const INTRUDER_CLASS: u16 = 1;

/// How long a flush may wait for the file writer.
const FLUSH_TIMEOUT: Duration = Duration::from_secs(60);

/// How long closing waits for a live viewer to receive what is queued.
const LIVE_DRAIN_TIMEOUT: Duration = Duration::from_secs(20);

/// Default address of `--connect`: a viewer's or server's proxy on this machine.
pub const DEFAULT_CONNECT_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

/// Where a recording is streamed live, besides (or instead of) its file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LiveTarget {
    /// Start a viewer (`rerun` on PATH) and stream to it.
    Spawn,
    /// Stream to a running viewer or server at this `rerun+http://HOST:PORT/proxy` address.
    Connect(String),
}

/// The file a recording is written to until it is closed: `X.partial.rrd`
/// for `X.rrd` (so the viewer still opens it), `X.partial` otherwise. On
/// close it is renamed to the target; a killed run leaves it behind.
pub fn partial_path(target: &Path) -> PathBuf {
    match target.extension().and_then(|e| e.to_str()) {
        Some("rrd") => target.with_extension("partial.rrd"),
        _ => {
            let mut name = target.as_os_str().to_owned();
            name.push(".partial");
            PathBuf::from(name)
        }
    }
}

/// Errors of the recording.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The file could not be created.
    #[error("recording {path}: {source}")]
    Create {
        path: PathBuf,
        source: std::io::Error,
    },
    /// Rerun refused the data or could not write it.
    #[error("recording: {0}")]
    Rerun(String),
    /// The finished file could not be moved to its target.
    #[error("recording {path}: cannot rename {partial} to it: {source}")]
    Rename {
        path: PathBuf,
        partial: PathBuf,
        source: std::io::Error,
    },
    /// The live viewer could not be started or reached.
    #[error("live view: {0}")]
    Live(String),
    /// The recorder was called out of order (a bug in the caller).
    #[error("recording: {0}")]
    Usage(&'static str),
}

impl RecordError {
    fn rerun(e: impl std::fmt::Display) -> Self {
        Self::Rerun(e.to_string())
    }
}

/// How a recording is written.
#[derive(Clone, Debug)]
pub struct RecorderOptions {
    /// Recording id (store id); identical ids let the viewer merge files.
    pub recording_id: String,
    /// Frames of temporal data sent together as one chunk per entity (1 = a
    /// chunk per frame); text-log lines go out at once. Buffered rows are sent
    /// on [`Recorder::flush`], [`Recorder::finish`] and drop.
    pub batch_frames: usize,
    /// Up axis of the default 3-D view.
    pub up: UpAxis,
    /// Write rerun's RRD footer (a chunk manifest for random access). Its
    /// Arrow field metadata is serialised in `HashMap` order, so it is the one
    /// part of the file whose bytes differ between identical runs; leave it
    /// out for byte-identical files (`rerun rrd optimize` adds it back).
    pub footer: bool,
    /// Segment of a run split over several files (0 for the first; a resume
    /// uses its start step): row and chunk ids of segment `s` start at
    /// `s << 32`, so files of the same recording id never share ids.
    pub segment: u64,
    /// Send the buffered rows at the first frame after this much wall-clock
    /// time, so a crash loses at most about that much. Chunks are then cut
    /// by time, not only every `batch_frames` frames: `None` keeps files
    /// byte-identical (`--reproducible`).
    pub flush_every: Option<Duration>,
    /// Also stream to a viewer while recording.
    pub live: Option<LiveTarget>,
}

impl RecorderOptions {
    /// Default options for `recording_id`.
    pub fn new(recording_id: impl Into<String>) -> Self {
        Self {
            recording_id: recording_id.into(),
            batch_frames: 10,
            up: UpAxis::Y,
            footer: true,
            segment: 0,
            flush_every: Some(Duration::from_secs(2)),
            live: None,
        }
    }
}

/// Zone bins of the profiles: centres and widths [m].
#[derive(Clone, Debug, PartialEq)]
struct Bins {
    centres: Vec<f64>,
    widths: Vec<f64>,
}

impl Bins {
    fn from_edges(edges: &[f64]) -> Self {
        let pairs = edges.windows(2);
        Self {
            centres: pairs.clone().map(|w| 0.5 * (w[0] + w[1])).collect(),
            widths: pairs.map(|w| w[1] - w[0]).collect(),
        }
    }

    fn uniform(n: usize, lo: f64, hi: f64) -> Self {
        let w = (hi - lo) / n.max(1) as f64;
        Self::from_edges(&(0..=n).map(|k| lo + w * k as f64).collect::<Vec<_>>())
    }
}

/// A recording written to an `.rrd` file.
pub struct Recorder {
    rec: rerun::RecordingStream,
    store_id: rerun::StoreId,
    seed: u64,
    ids: IdSource,
    options: RecorderOptions,
    time: Option<FrameTime>,
    frames_buffered: usize,
    scalars: BTreeMap<String, ScalarColumn>,
    /// Rows of other temporal entities waiting to be sent, one chunk each.
    pending: BTreeMap<String, ChunkBuilder>,
    /// Radii and class ids last logged per sphere entity (logged again only on change).
    sphere_attributes: BTreeMap<String, (Vec<f32>, Vec<u16>)>,
    entities: BTreeMap<String, EntityKind>,
    cell: Option<CellBounds>,
    line_radius: f32,
    zones: Option<Bins>,
    trails: Vec<Trail>,
    finished: bool,
    /// The file being written (closed before the rename), if any.
    file: Option<FileTarget>,
    live: Option<sink::LiveSink>,
    last_send: Instant,
    /// Entities covered by the last blueprint sent, and how many were sent.
    blueprint_entities: usize,
    blueprint_edition: u64,
}

/// The recording's file: written at `partial`, renamed to `target` on close.
struct FileTarget {
    slot: sink::FileSlot,
    partial: PathBuf,
    target: PathBuf,
    /// Delete the partial file on close instead (a run that failed to start).
    discard: bool,
}

impl Recorder {
    /// Creates `path` (and its directory) with default options.
    pub fn create(path: &Path, recording_id: &str) -> Result<Self, RecordError> {
        Self::create_with(path, RecorderOptions::new(recording_id))
    }

    /// Creates `path` (and its directory).
    pub fn create_with(path: &Path, options: RecorderOptions) -> Result<Self, RecordError> {
        Self::open(Some(path), options)
    }

    /// A recording to the file `path` (written at [`partial_path`] until
    /// closed), to the live target of `options`, or both.
    pub fn open(path: Option<&Path>, options: RecorderOptions) -> Result<Self, RecordError> {
        let seed = fnv1a(options.recording_id.as_bytes());
        let ids = IdSource::starting_at(seed, (options.segment & 0xffff_ffff) << 32);
        let mut sinks: Vec<Box<dyn rerun::sink::LogSink>> = Vec::new();
        let file = match path {
            Some(path) => {
                let (file, sink) = open_file(path, &options, ids.store_info_tuid())?;
                sinks.push(Box::new(sink));
                Some(file)
            }
            None => None,
        };
        let live = match &options.live {
            Some(target) => {
                let live = open_live(target, ids.store_info_tuid())?;
                sinks.push(Box::new(live.clone()));
                Some(live)
            }
            None => None,
        };
        let rec = rerun::RecordingStreamBuilder::new(layout::APPLICATION_ID)
            .recording_id(options.recording_id.as_str())
            .enabled(true)
            .send_properties(false)
            .set_sinks(sinks)
            .map_err(RecordError::rerun)?;
        rec.set_log_time_enabled(false);
        let store_id = rec
            .store_info()
            .map(|info| info.store_id)
            .ok_or(RecordError::Usage("recording stream has no store"))?;
        let mut recorder = Self {
            rec,
            store_id,
            seed,
            ids,
            options,
            time: None,
            frames_buffered: 0,
            scalars: BTreeMap::new(),
            pending: BTreeMap::new(),
            sphere_attributes: BTreeMap::new(),
            entities: BTreeMap::new(),
            cell: None,
            line_radius: 0.001,
            zones: None,
            trails: Vec::new(),
            finished: false,
            file,
            live,
            last_send: Instant::now(),
            blueprint_entities: 0,
            blueprint_edition: 0,
        };
        recorder.log_static_header()?;
        Ok(recorder)
    }

    fn log_static_header(&mut self) -> Result<(), RecordError> {
        let info = rerun::RecordingInfo::new().with_name(self.options.recording_id.as_str());
        self.send(
            &rerun::EntityPath::properties().to_string(),
            None,
            &info,
            None,
        )?;
        let ctx =
            rerun::AnnotationContext::new(CLASSES.iter().map(|(id, name, rgb)| {
                (*id, *name, rerun::Rgba32::from_rgb(rgb[0], rgb[1], rgb[2]))
            }));
        self.send("/", None, &ctx, None)?;
        let coordinates = match self.options.up {
            UpAxis::Y => rerun::ViewCoordinates::RIGHT_HAND_Y_UP(),
            UpAxis::Z => rerun::ViewCoordinates::RIGHT_HAND_Z_UP(),
        };
        self.send(layout::WORLD, None, &coordinates, None)
    }

    /// Builds and sends one chunk at once; remembers what the entity holds.
    fn send(
        &mut self,
        entity: &str,
        time: Option<FrameTime>,
        archetype: &dyn rerun::AsComponents,
        kind: Option<EntityKind>,
    ) -> Result<(), RecordError> {
        if self.finished {
            return Err(RecordError::Usage("recording already finished"));
        }
        let chunk = self.ids.chunk_of(entity, time, archetype)?;
        self.rec.send_chunk(chunk);
        if let Some(kind) = kind {
            self.entities.entry(entity.to_owned()).or_insert(kind);
        }
        Ok(())
    }

    /// Adds a row at the current time to the entity's pending chunk.
    fn push_row(
        &mut self,
        entity: &str,
        archetype: &dyn rerun::AsComponents,
        kind: EntityKind,
    ) -> Result<(), RecordError> {
        if self.finished {
            return Err(RecordError::Usage("recording already finished"));
        }
        let row_id = self.ids.row();
        let timepoint = self.now().timepoint();
        let builder = match self.pending.remove(entity) {
            Some(b) => b,
            None => ChunkBuilder::new(self.ids.chunk(), entity.into()),
        };
        self.pending.insert(
            entity.to_owned(),
            builder.with_archetype(row_id, timepoint, archetype),
        );
        self.entities.entry(entity.to_owned()).or_insert(kind);
        Ok(())
    }

    /// The current frame time; data before the first [`Self::set_time`] goes to step 0.
    fn now(&self) -> FrameTime {
        self.time.unwrap_or(FrameTime::new(0, 0.0))
    }

    /// The resolved scenario (TOML) and the derived quantities, static.
    pub fn log_scenario(
        &mut self,
        toml_text: &str,
        derived: &[(&str, f64)],
    ) -> Result<(), RecordError> {
        let mut text = String::from("# Derived quantities\n\n");
        for (name, value) in derived {
            text.push_str(&format!("- {name} = {value:.6e}\n"));
        }
        let scenario = rerun::TextDocument::new(format!("```toml\n{toml_text}\n```"))
            .with_media_type(rerun::MediaType::markdown());
        self.send(
            layout::SCENARIO,
            None,
            &scenario,
            Some(EntityKind::TextDocument),
        )?;
        let derived = rerun::TextDocument::new(text).with_media_type(rerun::MediaType::markdown());
        self.send(
            layout::SCENARIO_DERIVED,
            None,
            &derived,
            Some(EntityKind::TextDocument),
        )
    }

    /// The cell outline, static; also the geometry of the intruder paths and the
    /// 3-D camera. `diameter` [m] sets the width of drawn lines.
    pub fn log_cell(&mut self, cell: CellBounds, diameter: f64) -> Result<(), RecordError> {
        let f = |v: [f64; 3]| v.map(|x| x as f32);
        let centre = std::array::from_fn(|k| (cell.lo[k] + cell.hi[k]) * 0.5);
        let half = std::array::from_fn(|k| (cell.hi[k] - cell.lo[k]) * 0.5);
        self.line_radius = (0.05 * diameter) as f32;
        let outline = rerun::Boxes3D::from_centers_and_half_sizes([f(centre)], [f(half)])
            .with_radii([self.line_radius * 0.5])
            .with_colors([rerun::Color::from_rgb(120, 120, 120)]);
        self.send(layout::CELL, None, &outline, Some(EntityKind::Spatial))?;
        self.cell = Some(cell);
        self.trails.clear();
        Ok(())
    }

    /// A flat floor at height `z` spanning the cell in x and y, static.
    pub fn log_floor(&mut self, z: f64) -> Result<(), RecordError> {
        let cell = self
            .cell
            .ok_or(RecordError::Usage("log_cell must precede log_floor"))?;
        let centre = [
            ((cell.lo[0] + cell.hi[0]) * 0.5) as f32,
            ((cell.lo[1] + cell.hi[1]) * 0.5) as f32,
            z as f32,
        ];
        let half = [
            ((cell.hi[0] - cell.lo[0]) * 0.5) as f32,
            ((cell.hi[1] - cell.lo[1]) * 0.5) as f32,
            0.0,
        ];
        let floor = rerun::Boxes3D::from_centers_and_half_sizes([centre], [half])
            .with_fill_mode(rerun::FillMode::Solid)
            .with_colors([rerun::Color::from_unmultiplied_rgba(150, 150, 150, 120)]);
        self.send(layout::FLOOR, None, &floor, Some(EntityKind::Spatial))
    }

    /// Starts a frame: what follows is logged at this step and simulated
    /// time [s]. Before it, the rows buffered so far are sent when
    /// `batch_frames` frames are buffered or `flush_every` has passed, and
    /// the blueprint is sent again when the last frame logged new entities.
    pub fn set_time(&mut self, step: u64, sim_time: f64) -> Result<(), RecordError> {
        let time = FrameTime::new(step, sim_time);
        if self.time.is_some_and(|t| t != time) {
            let timed_out = self
                .options
                .flush_every
                .is_some_and(|every| self.last_send.elapsed() >= every);
            self.frames_buffered += 1;
            // Mid-run blueprints (for live views and files cut short) only
            // when chunks are cut by time anyway: the reproducible mode sends
            // it once, at close, so identical runs give identical bytes.
            let early_blueprint = self.options.flush_every.is_some() || self.live.is_some();
            if early_blueprint && self.entities.len() != self.blueprint_entities {
                self.send_pending()?;
                self.drain_batcher()?;
                self.send_blueprint()?;
                self.frames_buffered = 1;
            } else if self.frames_buffered > self.options.batch_frames.max(1) || timed_out {
                self.send_pending()?;
                self.frames_buffered = 1;
            }
        } else if self.time.is_none() {
            self.frames_buffered = 1;
        }
        self.time = Some(time);
        Ok(())
    }

    /// Spheres as points with radii [m] and class ids at the current time.
    /// Radii and class ids are logged only when they differ from the last
    /// ones of this entity (latest-at fills them in).
    pub fn log_spheres(
        &mut self,
        entity: &str,
        positions: &[[f32; 3]],
        radii: &[f32],
        class_ids: &[u16],
    ) -> Result<(), RecordError> {
        let mut points = rerun::Points3D::update_fields().with_positions(positions.iter().copied());
        let unchanged = self
            .sphere_attributes
            .get(entity)
            .is_some_and(|(r, c)| r.as_slice() == radii && c.as_slice() == class_ids);
        if !unchanged {
            points = points
                .with_radii(radii.iter().copied())
                .with_class_ids(class_ids.iter().copied());
            self.sphere_attributes
                .insert(entity.to_owned(), (radii.to_vec(), class_ids.to_vec()));
        }
        self.push_row(entity, &points, EntityKind::Spatial)
    }

    /// The free spheres ([`layout::PARTICLES`]).
    pub fn log_particles(
        &mut self,
        positions: &[[f32; 3]],
        radii: &[f32],
        class_ids: &[u16],
    ) -> Result<(), RecordError> {
        self.log_spheres(layout::PARTICLES, positions, radii, class_ids)
    }

    /// Extends the intruder trajectories with this frame's wrapped centres
    /// [m], one per intruder; logs nothing (see [`Self::log_intruder_path`]).
    pub fn track_intruders(&mut self, wrapped_centres: &[[f64; 3]]) -> Result<(), RecordError> {
        let cell = self
            .cell
            .ok_or(RecordError::Usage("log_cell must precede track_intruders"))?;
        if self.trails.len() != wrapped_centres.len() {
            self.trails = (0..wrapped_centres.len())
                .map(|_| Trail::new(cell, layout::INTRUDER_PATH_MAX_POINTS))
                .collect();
        }
        for (trail, p) in self.trails.iter_mut().zip(wrapped_centres) {
            trail.push(*p);
        }
        Ok(())
    }

    /// The intruder trajectories so far (for checkpoints).
    pub fn trails(&self) -> &[Trail] {
        &self.trails
    }

    /// Continues the trajectories of a checkpointed run.
    pub fn restore_trails(&mut self, trails: Vec<Trail>) {
        self.trails = trails;
    }

    /// Logs the trajectories so far ([`layout::INTRUDER_PATH`]): all strips of
    /// all intruders, in the intruder colour.
    pub fn log_intruder_path(&mut self) -> Result<(), RecordError> {
        let strips: Vec<Vec<[f32; 3]>> = self.trails.iter().flat_map(Trail::strips).collect();
        if strips.is_empty() {
            return Ok(());
        }
        let n = strips.len();
        let path = rerun::LineStrips3D::new(strips)
            .with_radii([2.0 * self.line_radius])
            .with_class_ids(std::iter::repeat_n(INTRUDER_CLASS, n));
        self.push_row(layout::INTRUDER_PATH, &path, EntityKind::Spatial)
    }

    /// Net contact force [N] on each intruder as arrows from its centre [m],
    /// [`layout::INTRUDER_FORCE_SCALE`] metres per newton.
    pub fn log_intruder_forces(
        &mut self,
        centres: &[[f64; 3]],
        forces: &[[f64; 3]],
    ) -> Result<(), RecordError> {
        if centres.len() != forces.len() {
            return Err(RecordError::Usage("one force per intruder centre"));
        }
        let s = layout::INTRUDER_FORCE_SCALE;
        let arrows =
            rerun::Arrows3D::from_vectors(forces.iter().map(|f| f.map(|x| (x * s) as f32)))
                .with_origins(centres.iter().map(|c| c.map(|x| x as f32)))
                .with_radii([self.line_radius])
                .with_class_ids(std::iter::repeat_n(INTRUDER_CLASS, centres.len()));
        self.push_row(layout::INTRUDER_FORCE, &arrows, EntityKind::Spatial)
    }

    /// Sets the y-zone edges [m] (`M + 1` values) used as the abscissa of the profiles.
    pub fn set_zones(&mut self, edges: &[f64]) {
        self.zones = (edges.len() >= 2).then(|| Bins::from_edges(edges));
    }

    /// One profile over the y-zones at the current time: `quantity_path` is
    /// relative to [`layout::PROFILES`] (e.g. `velocity`, `long_term/velocity`,
    /// `large/temperature`; see [`layout::profile`]).
    pub fn log_profile(&mut self, quantity_path: &str, values: &[f64]) -> Result<(), RecordError> {
        let bins = self
            .zones
            .clone()
            .filter(|b| b.centres.len() == values.len());
        self.log_bars(&layout::profile_path(quantity_path), values, bins)
    }

    /// A BarChart `entity` of `values` over the bins between `edges` [m]
    /// (`values.len() + 1` edges) at the current time.
    pub fn log_bars_over(
        &mut self,
        entity: &str,
        values: &[f64],
        edges: &[f64],
    ) -> Result<(), RecordError> {
        if edges.len() != values.len() + 1 {
            return Err(RecordError::Usage("one more bin edge than values"));
        }
        self.log_bars(entity, values, Some(Bins::from_edges(edges)))
    }

    /// A histogram with `counts.len()` equal bins over `range` at the current
    /// time (e.g. [`layout::HISTOGRAM_COLLISION_ANGLE`] over (0, 360) degrees).
    pub fn log_histogram(
        &mut self,
        entity: &str,
        counts: &[f64],
        range: (f64, f64),
    ) -> Result<(), RecordError> {
        let bins = Bins::uniform(counts.len(), range.0, range.1);
        self.log_bars(entity, counts, Some(bins))
    }

    fn log_bars(
        &mut self,
        entity: &str,
        values: &[f64],
        bins: Option<Bins>,
    ) -> Result<(), RecordError> {
        let mut chart = rerun::BarChart::new(values.to_vec());
        if let Some(bins) = bins {
            chart = chart
                .with_abscissa(bins.centres)
                .with_widths(bins.widths.into_iter().map(|w| w as f32));
        }
        self.push_row(entity, &chart, EntityKind::BarChart)
    }

    /// A 2-D array of f64 at the current time (a Tensor with named axes),
    /// e.g. a scalogram `|W(s, x)|` of `shape = [scales, positions]`, row-major.
    pub fn log_matrix(
        &mut self,
        entity: &str,
        shape: [usize; 2],
        values: &[f64],
        axis_names: [&str; 2],
    ) -> Result<(), RecordError> {
        if shape[0] * shape[1] != values.len() {
            return Err(RecordError::Usage(
                "log_matrix: shape does not match the values",
            ));
        }
        let data = rerun::datatypes::TensorData::new(
            vec![shape[0] as u64, shape[1] as u64],
            rerun::datatypes::TensorBuffer::F64(values.to_vec().into()),
        )
        .with_dim_names(axis_names);
        self.push_row(entity, &rerun::Tensor::new(data), EntityKind::Tensor)
    }

    /// One scalar sample at the current time (buffered; see
    /// [`RecorderOptions::batch_frames`]). The first sample of an entity
    /// also logs its static SeriesLines name ([`layout::scalar`]).
    pub fn log_scalar(&mut self, entity: &str, value: f64) -> Result<(), RecordError> {
        if self.finished {
            return Err(RecordError::Usage("recording already finished"));
        }
        if !self.entities.contains_key(entity) {
            let name = layout::scalar::find(entity).map_or_else(
                || entity.trim_start_matches("/scalars/").to_owned(),
                |s| s.name.to_owned(),
            );
            let lines = rerun::SeriesLines::new().with_names([name]);
            self.send(entity, None, &lines, Some(EntityKind::Scalars))?;
        }
        let row_id = self.ids.row();
        let time = self.now();
        self.scalars
            .entry(entity.to_owned())
            .or_default()
            .push(row_id, time, value);
        Ok(())
    }

    /// A text log line ([`layout::LOG`]) at the current time; `level` is
    /// `INFO`, `WARN`, `ERROR`, ...
    pub fn log_text(&mut self, level: &str, text: &str) -> Result<(), RecordError> {
        let line = rerun::TextLog::new(text).with_level(level);
        self.send(
            layout::LOG,
            Some(self.now()),
            &line,
            Some(EntityKind::TextLog),
        )
    }

    /// Sends every buffered row, one chunk per entity.
    fn send_pending(&mut self) -> Result<(), RecordError> {
        let mut chunks = Vec::new();
        for (entity, column) in &mut self.scalars {
            if !column.is_empty() {
                chunks.push(column.take_chunk(self.ids.chunk(), entity)?);
            }
        }
        for (_, builder) in std::mem::take(&mut self.pending) {
            chunks.push(builder.build().map_err(RecordError::rerun)?);
        }
        self.rec.send_chunks(chunks);
        self.last_send = Instant::now();
        Ok(())
    }

    /// Waits until the chunks sent so far have passed rerun's batcher, so
    /// what is sent directly (the blueprint) follows them in a fixed order.
    fn drain_batcher(&self) -> Result<(), RecordError> {
        self.rec
            .flush_with_timeout(FLUSH_TIMEOUT)
            .map_err(RecordError::rerun)
    }

    /// Sends the buffered rows and waits until everything is on disk.
    pub fn flush(&mut self) -> Result<(), RecordError> {
        if self.finished {
            return Ok(());
        }
        self.send_pending()?;
        self.frames_buffered = 0;
        self.rec.flush_blocking().map_err(RecordError::rerun)
    }

    /// Sends the buffered rows and the default blueprint, and closes the
    /// file. Dropping a recorder does the same, ignoring errors.
    pub fn finish(mut self) -> Result<(), RecordError> {
        self.close()
    }

    /// Closes the recording and deletes its file: for a run that failed
    /// before it started, so no empty recording is left.
    pub fn discard(mut self) {
        if let Some(file) = &mut self.file {
            file.discard = true;
        }
        let _ = self.close();
    }

    fn close(&mut self) -> Result<(), RecordError> {
        if self.finished {
            return Ok(());
        }
        let scalars = self.send_pending();
        // Chunks reach the file through the batcher thread, the blueprint
        // messages directly: drain the chunks first so the order is fixed.
        let drained = self.drain_batcher();
        let blueprint =
            if self.entities.len() != self.blueprint_entities || self.blueprint_edition == 0 {
                self.send_blueprint()
            } else {
                Ok(())
            };
        self.finished = true;
        let flushed = self.drain_batcher();
        let renamed = self.file.take().map_or(Ok(()), finish_file);
        let dropped = self.live.as_ref().map_or(0, |l| {
            l.dropped().load(std::sync::atomic::Ordering::Relaxed)
        });
        if dropped > 0 {
            eprintln!(
                "granular: the live viewer did not keep up; {dropped} messages were left out of the stream (the file has them)"
            );
        }
        if let Some(live) = self.live.take()
            && !live.drain(LIVE_DRAIN_TIMEOUT)
        {
            eprintln!(
                "granular: the live viewer did not take the whole recording (the file has it)"
            );
        }
        scalars
            .and(drained)
            .and(blueprint)
            .and(flushed)
            .and(renamed)
    }

    fn send_blueprint(&mut self) -> Result<(), RecordError> {
        let source = self
            .rec
            .store_info()
            .map(|info| info.store_source)
            .ok_or(RecordError::Usage("recording stream has no store"))?;
        let input = BlueprintInput {
            entities: &self.entities,
            cell: self.cell,
            up: self.options.up,
        };
        let (msgs, activation) = blueprint::blueprint_messages(
            &self.store_id,
            source,
            self.seed,
            self.blueprint_edition,
            &input,
        )?;
        self.rec.send_blueprint(msgs, activation);
        self.blueprint_entities = self.entities.len();
        self.blueprint_edition += 1;
        Ok(())
    }

    /// Entity paths logged so far.
    pub fn logged_entities(&self) -> impl Iterator<Item = &str> {
        self.entities.keys().map(String::as_str)
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        let _ = self.close();
    }
}

/// Creates the directory of `path` and a file sink at its partial path.
fn open_file(
    path: &Path,
    options: &RecorderOptions,
    store_info_id: rerun::external::re_tuid::Tuid,
) -> Result<(FileTarget, sink::ReproducibleFileSink), RecordError> {
    let create_err = |source| RecordError::Create {
        path: path.to_owned(),
        source,
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(create_err)?;
    }
    let partial = partial_path(path);
    let file_options = rerun::sink::FileSinkOptions {
        write_footer: options.footer,
    };
    let file =
        rerun::sink::FileSink::with_options(&partial, file_options).map_err(|e| match e {
            rerun::sink::FileSinkError::CreateFile { source, .. } => create_err(source),
            other => RecordError::rerun(other),
        })?;
    let slot: sink::FileSlot = std::sync::Arc::new(std::sync::Mutex::new(Some(file)));
    let sink = sink::ReproducibleFileSink::new(std::sync::Arc::clone(&slot), store_info_id);
    let target = FileTarget {
        slot,
        partial,
        target: path.to_owned(),
        discard: false,
    };
    Ok((target, sink))
}

/// Closes the file (footer) and renames it to its target, or deletes it.
fn finish_file(file: FileTarget) -> Result<(), RecordError> {
    sink::close_file(&file.slot);
    if file.discard {
        let _ = std::fs::remove_file(&file.partial);
        return Ok(());
    }
    std::fs::rename(&file.partial, &file.target).map_err(|source| RecordError::Rename {
        path: file.target.clone(),
        partial: file.partial.clone(),
        source,
    })?;
    // Make the rename durable too (best effort: not every platform opens directories).
    let dir = file.target.parent().filter(|d| !d.as_os_str().is_empty());
    if let Some(d) = dir.and_then(|d| std::fs::File::open(d).ok()) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Starts the viewer if asked, and a live sink to it.
fn open_live(
    target: &LiveTarget,
    store_info_id: rerun::external::re_tuid::Tuid,
) -> Result<sink::LiveSink, RecordError> {
    let url = match target {
        LiveTarget::Connect(url) => url.clone(),
        LiveTarget::Spawn => {
            let opts = rerun::SpawnOptions::default();
            rerun::spawn(&opts).map_err(|e| {
                RecordError::Live(format!(
                    "--spawn: cannot start the viewer `{}`: {e}",
                    opts.executable_name
                ))
            })?;
            format!("rerun+http://127.0.0.1:{}/proxy", opts.port)
        }
    };
    sink::LiveSink::connect(&url, store_info_id).map_err(RecordError::Live)
}

/// FNV-1a, a stable 64-bit hash (ids and recording ids must not change
/// between Rust versions, as `DefaultHasher` may).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}
