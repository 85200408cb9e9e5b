//! Reading recordings back with rerun's own decoder: the file is loaded into
//! `ChunkStore`s (one per store: the recording and its blueprint) and the
//! chunks are read with rerun's component deserialisers.
//!
//! "At a step" means latest-at, as the viewer shows it: the last row logged
//! at or before that step (ties: the last logged).

use super::layout;
use rerun::external::arrow::array::{Array, ListArray};
use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::Chunk;
use rerun::log::LogMsg;
use rerun::{
    ChunkStore, ChunkStoreConfig, ComponentIdentifier, EntityPath, Loggable, StoreId, StoreKind,
};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Errors of reading a recording.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file could not be opened.
    #[error("cannot open {path}: {source}")]
    Open {
        path: PathBuf,
        source: std::io::Error,
    },
    /// The file is not a readable .rrd.
    #[error("{path} is not a readable Rerun recording: {message}")]
    Decode { path: PathBuf, message: String },
    /// The file holds no recording store.
    #[error("{path} holds no recording{}", if *.stores == 0 { " (no Rerun data at all)" } else { "" })]
    NoRecording { path: PathBuf, stores: usize },
    /// Nothing was logged to the entity.
    #[error("no entity {entity} in the recording")]
    NoEntity { entity: String },
    /// The entity has no row of the requested component (at that step).
    #[error("{entity} has no {component}{}", .step.map(|s| format!(" at or before step {s}")).unwrap_or_default())]
    NoData {
        entity: String,
        component: String,
        step: Option<i64>,
    },
    /// The component's data has an unexpected type.
    #[error("{entity}: cannot read {component}: {message}")]
    BadData {
        entity: String,
        component: String,
        message: String,
    },
}

/// One entity of a recording.
#[derive(Clone, Debug, PartialEq)]
pub struct EntityInfo {
    /// Entity path, e.g. `/world/particles`.
    pub path: String,
    /// Archetypes logged to it (short names, e.g. `Points3D`).
    pub archetypes: Vec<String>,
    /// Components logged to it (e.g. `Points3D:positions`).
    pub components: Vec<String>,
    /// Static rows.
    pub static_rows: usize,
    /// Rows on the `step` timeline.
    pub temporal_rows: usize,
    /// First and last step.
    pub step_range: Option<(i64, i64)>,
    /// First and last simulated time [s].
    pub sim_time_range: Option<(f64, f64)>,
}

/// Sphere points of one row.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Points {
    /// Centres [m].
    pub positions: Vec<[f32; 3]>,
    /// Radii [m] (empty if not logged).
    pub radii: Vec<f32>,
    /// Class ids (empty if not logged).
    pub class_ids: Vec<u16>,
}

/// Arrows of one row.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Arrows {
    /// Tails [m] (empty if not logged).
    pub origins: Vec<[f32; 3]>,
    /// Vectors [m].
    pub vectors: Vec<[f32; 3]>,
}

/// One TextLog line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LogLine {
    /// Step it was logged at.
    pub step: i64,
    /// Level (`INFO`, `WARN`, `ERROR`, ...).
    pub level: String,
    /// Text.
    pub text: String,
}

/// The default blueprint found in a file.
#[derive(Clone, Debug, PartialEq)]
pub struct BlueprintInfo {
    /// Blueprint store id (recording id part).
    pub store: String,
    /// Number of chunks in the blueprint store.
    pub chunks: usize,
    /// The views: (class, display name, origin).
    pub views: Vec<(String, String, String)>,
}

/// One Scalars sample with the times it was logged at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimedScalar {
    /// On the `step` timeline, if logged there.
    pub step: Option<i64>,
    /// On the `sim_time` timeline [s], if logged there.
    pub sim_time: Option<f64>,
    pub value: f64,
}

/// How completely a file was read.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Completeness {
    /// Rerun's RRD footer was found (a run that closed its recording writes one).
    pub footer: bool,
    /// Bytes after the last complete message (a message cut by a crash), ignored.
    pub trailing_bytes: u64,
    /// Why decoding stopped before the end of the file, if it did.
    pub stopped_by: Option<String>,
    /// Chunks recovered (all stores).
    pub chunks: usize,
}

impl Completeness {
    /// The file ends without a footer or with a broken message: a run that
    /// was killed, or a file still being written.
    pub fn cut_short(&self) -> bool {
        !self.footer || self.trailing_bytes > 0 || self.stopped_by.is_some()
    }
}

impl std::fmt::Display for Completeness {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if !self.cut_short() {
            return write!(f, "complete ({} chunks)", self.chunks);
        }
        write!(
            f,
            "cut short: {} chunks recovered, no RRD footer",
            self.chunks
        )?;
        if self.trailing_bytes > 0 {
            write!(
                f,
                ", {} trailing bytes of an incomplete message ignored",
                self.trailing_bytes
            )?;
        }
        if let Some(why) = &self.stopped_by {
            write!(f, ", decoding stopped: {why}")?;
        }
        Ok(())
    }
}

/// A recording loaded in memory.
pub struct Recording {
    path: PathBuf,
    recording: ChunkStore,
    blueprint: Option<ChunkStore>,
    completeness: Completeness,
}

/// Every complete message of the file at `path`, in order, and how far
/// the file could be read: the whole file is scanned, as rerun's own reader
/// does, so a file cut short by a crash gives all its complete messages.
pub fn read_messages(path: &Path) -> Result<(Vec<LogMsg>, Completeness), ReadError> {
    let file = std::fs::File::open(path).map_err(|source| ReadError::Open {
        path: path.to_owned(),
        source,
    })?;
    let len = file.metadata().map(|m| m.len()).unwrap_or(0);
    let decode = |message: String| ReadError::Decode {
        path: path.to_owned(),
        message,
    };
    // The decoder must never take the process down on a corrupt file.
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let reader = std::io::BufReader::new(file);
        let mut decoder = DecoderApp::decode_eager(reader).map_err(|e| decode(e.to_string()))?;
        let mut messages = Vec::new();
        let mut stopped_by = None;
        for msg in decoder.by_ref() {
            match msg {
                Ok(msg) => messages.push(msg),
                Err(e) => {
                    stopped_by = Some(e.to_string());
                    break;
                }
            }
        }
        let footer = decoder
            .rrd_manifests()
            .map(|m| !m.is_empty())
            .unwrap_or(false);
        let trailing_bytes = if stopped_by.is_none() {
            len.saturating_sub(decoder.num_bytes_processed())
        } else {
            0
        };
        let chunks = messages
            .iter()
            .filter(|m| matches!(m, LogMsg::ArrowMsg(..)))
            .count();
        let completeness = Completeness {
            footer,
            trailing_bytes,
            stopped_by,
            chunks,
        };
        Ok((messages, completeness))
    }))
    .map_err(|_| decode("the decoder panicked".into()))?
}

/// The stores of `messages`, as `ChunkStore::from_rrd_reader` builds them.
fn into_stores(
    messages: Vec<LogMsg>,
    path: &Path,
) -> Result<BTreeMap<StoreId, ChunkStore>, ReadError> {
    let config = ChunkStoreConfig::COMPACTION_DISABLED;
    let decode = |message: String| ReadError::Decode {
        path: path.to_owned(),
        message,
    };
    let mut stores = BTreeMap::new();
    for msg in messages {
        match msg {
            LogMsg::SetStoreInfo(info) => {
                let id = info.info.store_id;
                stores
                    .entry(id.clone())
                    .or_insert_with(|| ChunkStore::new(id, config.clone()));
            }
            LogMsg::ArrowMsg(store_id, msg) => {
                let store = stores
                    .get_mut(&store_id)
                    .ok_or_else(|| decode(format!("chunk of unknown store {store_id:?}")))?;
                let chunk = Chunk::from_arrow_msg(&msg).map_err(|e| decode(e.to_string()))?;
                store
                    .insert_chunk(&Arc::new(chunk))
                    .map_err(|e| decode(e.to_string()))?;
            }
            LogMsg::BlueprintActivationCommand(_) => {}
        }
    }
    Ok(stores)
}

impl Recording {
    /// Loads `path`; the first recording store is the one read.
    /// A file without a footer (cut short) gives what it holds; see
    /// [`Self::completeness`].
    pub fn open(path: &Path) -> Result<Self, ReadError> {
        let (messages, completeness) = read_messages(path)?;
        let stores = into_stores(messages, path)?;
        let n_stores = stores.len();
        let mut recording = None;
        let mut blueprint = None;
        for (id, store) in stores {
            match id.kind() {
                StoreKind::Recording if recording.is_none() => recording = Some(store),
                StoreKind::Blueprint if blueprint.is_none() => blueprint = Some(store),
                _ => {}
            }
        }
        let recording = recording.ok_or_else(|| ReadError::NoRecording {
            path: path.to_owned(),
            stores: n_stores,
        })?;
        Ok(Self {
            path: path.to_owned(),
            recording,
            blueprint,
            completeness,
        })
    }

    /// Whether the file was complete, or cut short (and what was recovered).
    pub fn completeness(&self) -> &Completeness {
        &self.completeness
    }

    /// The file this was loaded from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Application id and recording id.
    pub fn store_id(&self) -> (String, String) {
        let id = self.recording.id();
        (
            id.application_id().to_string(),
            id.recording_id().to_string(),
        )
    }

    fn chunks_of(&self, entity: &str) -> Vec<&Arc<Chunk>> {
        let path = EntityPath::from(entity);
        self.recording
            .iter_physical_chunks()
            .filter(|c| *c.entity_path() == path)
            .collect()
    }

    fn chunks_or_err(&self, entity: &str) -> Result<Vec<&Arc<Chunk>>, ReadError> {
        let chunks = self.chunks_of(entity);
        if chunks.is_empty() {
            return Err(ReadError::NoEntity {
                entity: entity.to_owned(),
            });
        }
        Ok(chunks)
    }

    /// Every entity with its archetypes, row counts and time ranges, sorted by path.
    pub fn entities(&self) -> Vec<EntityInfo> {
        let step = rerun::TimelineName::from_static_str(layout::TIMELINE_STEP);
        let sim_time = rerun::TimelineName::from_static_str(layout::TIMELINE_SIM_TIME);
        let mut out: BTreeMap<String, EntityInfo> = BTreeMap::new();
        for chunk in self.recording.iter_physical_chunks() {
            let path = chunk.entity_path().to_string();
            let info = out.entry(path.clone()).or_insert_with(|| EntityInfo {
                path,
                archetypes: Vec::new(),
                components: Vec::new(),
                static_rows: 0,
                temporal_rows: 0,
                step_range: None,
                sim_time_range: None,
            });
            for d in chunk.component_descriptors() {
                if let Some(a) = d.archetype {
                    let a = a.short_name().to_owned();
                    if !info.archetypes.contains(&a) {
                        info.archetypes.push(a);
                    }
                }
                let c = d.component.to_string();
                if !info.components.contains(&c) {
                    info.components.push(c);
                }
            }
            if chunk.is_static() {
                info.static_rows += chunk.num_rows();
                continue;
            }
            if let Some(col) = chunk.timelines().get(&step) {
                info.temporal_rows += col.num_rows();
                let r = col.time_range();
                let (lo, hi) = (r.min().as_i64(), r.max().as_i64());
                info.step_range = Some(
                    info.step_range
                        .map_or((lo, hi), |(a, b)| (a.min(lo), b.max(hi))),
                );
            }
            if let Some(col) = chunk.timelines().get(&sim_time) {
                let r = col.time_range();
                let (lo, hi) = (
                    r.min().as_i64() as f64 * 1e-9,
                    r.max().as_i64() as f64 * 1e-9,
                );
                info.sim_time_range = Some(
                    info.sim_time_range
                        .map_or((lo, hi), |(a, b)| (a.min(lo), b.max(hi))),
                );
            }
        }
        for info in out.values_mut() {
            info.archetypes.sort();
            info.components.sort();
        }
        out.into_values().collect()
    }

    /// Every sample of a Scalars entity as (step, value), in step order.
    pub fn scalar_series(&self, entity: &str) -> Result<Vec<(i64, f64)>, ReadError> {
        let component = rerun::Scalars::descriptor_scalars().component;
        let mut rows: Vec<(i64, rerun::log::RowId, f64)> = Vec::new();
        for chunk in self.chunks_or_err(entity)? {
            let Some(steps) = step_column(chunk) else {
                continue;
            };
            let batches = read_column::<rerun::components::Scalar>(chunk, component, entity)?;
            for ((row_id, step), batch) in chunk.row_ids().zip(steps).zip(batches) {
                if let Some(value) = batch.and_then(|b| b.first().copied()) {
                    rows.push((step, row_id, value.0.0));
                }
            }
        }
        if rows.is_empty() {
            return Err(no_data(entity, component, None));
        }
        rows.sort_by_key(|(step, row_id, _)| (*step, *row_id));
        Ok(rows.into_iter().map(|(s, _, v)| (s, v)).collect())
    }

    /// Every sample of a Scalars entity with its `step` and `sim_time` [s]
    /// (either may be absent, e.g. in a file another program wrote), ordered
    /// by step, then sim_time, then log order. Rows on neither timeline are
    /// skipped. A `sim_time` duration or timestamp timeline is read in
    /// seconds; a sequence one as its integer value.
    pub fn scalar_samples(&self, entity: &str) -> Result<Vec<TimedScalar>, ReadError> {
        let component = rerun::Scalars::descriptor_scalars().component;
        let sim_name = rerun::TimelineName::from_static_str(layout::TIMELINE_SIM_TIME);
        let mut rows = Vec::new();
        for chunk in self.chunks_or_err(entity)? {
            let steps = step_column(chunk);
            let times = chunk.timelines().get(&sim_name).map(|c| {
                let scale = match c.timeline().typ() {
                    rerun::time::TimeType::Sequence => 1.0,
                    _ => 1e-9,
                };
                (c.times_raw().to_vec(), scale)
            });
            if steps.is_none() && times.is_none() {
                continue;
            }
            let batches = read_column::<rerun::components::Scalar>(chunk, component, entity)?;
            for (i, (row_id, batch)) in chunk.row_ids().zip(batches).enumerate() {
                let Some(value) = batch.and_then(|b| b.first().copied()) else {
                    continue;
                };
                let step = steps.as_ref().map(|s| s[i]);
                let raw_time = times.as_ref().map(|t| t.0[i]);
                let sample = TimedScalar {
                    step,
                    sim_time: times.as_ref().map(|t| t.0[i] as f64 * t.1),
                    value: value.0.0,
                };
                rows.push(((step, raw_time, row_id), sample));
            }
        }
        if rows.is_empty() {
            return Err(no_data(entity, component, None));
        }
        rows.sort_by_key(|(key, _)| *key);
        Ok(rows.into_iter().map(|(_, s)| s).collect())
    }

    /// The batch of `component` at `step` (latest-at; static data shadows
    /// temporal data, as in the viewer). Only the winning row is deserialised.
    fn latest_at<C: Loggable>(
        &self,
        entity: &str,
        component: ComponentIdentifier,
        step: i64,
    ) -> Result<Vec<C>, ReadError> {
        // (static?, step, row id) orders candidates; the largest wins.
        let mut best: Option<((bool, i64, rerun::log::RowId), &Chunk, usize)> = None;
        for chunk in self.chunks_or_err(entity)? {
            let Some(list) = chunk.components().get_array(component) else {
                continue;
            };
            let steps = match step_column(chunk) {
                Some(s) => s,
                None if chunk.is_static() => vec![i64::MIN; chunk.num_rows()],
                None => continue,
            };
            for (row, (row_id, s)) in chunk.row_ids().zip(steps).enumerate() {
                let key = (chunk.is_static(), s, row_id);
                if (key.0 || s <= step)
                    && !list.is_null(row)
                    && best.as_ref().is_none_or(|(k, _, _)| key > *k)
                {
                    best = Some((key, chunk, row));
                }
            }
        }
        let (_, chunk, row) = best.ok_or_else(|| no_data(entity, component, Some(step)))?;
        let list = chunk
            .components()
            .get_array(component)
            .ok_or_else(|| no_data(entity, component, Some(step)))?;
        C::from_arrow(list.value(row).as_ref()).map_err(|e| ReadError::BadData {
            entity: entity.to_owned(),
            component: component.to_string(),
            message: e.to_string(),
        })
    }

    /// Points3D at `step`: positions, and radii and class ids where logged.
    pub fn points_at(&self, entity: &str, step: i64) -> Result<Points, ReadError> {
        let positions: Vec<rerun::components::Position3D> = self.latest_at(
            entity,
            rerun::Points3D::descriptor_positions().component,
            step,
        )?;
        let radii: Vec<rerun::components::Radius> = self
            .latest_at(entity, rerun::Points3D::descriptor_radii().component, step)
            .unwrap_or_default();
        let class_ids: Vec<rerun::components::ClassId> = self
            .latest_at(
                entity,
                rerun::Points3D::descriptor_class_ids().component,
                step,
            )
            .unwrap_or_default();
        Ok(Points {
            positions: positions.iter().map(|p| p.0.0).collect(),
            radii: radii.iter().map(|r| r.0.0).collect(),
            class_ids: class_ids.iter().map(|c| c.0.0).collect(),
        })
    }

    /// BarChart values at `step`, as f64.
    pub fn bar_chart_at(&self, entity: &str, step: i64) -> Result<Vec<f64>, ReadError> {
        let component = rerun::BarChart::descriptor_values().component;
        let tensors: Vec<rerun::components::TensorData> =
            self.latest_at(entity, component, step)?;
        let tensor = tensors
            .into_iter()
            .next()
            .ok_or_else(|| no_data(entity, component, Some(step)))?;
        tensor_values(&tensor.0).ok_or_else(|| ReadError::BadData {
            entity: entity.to_owned(),
            component: component.to_string(),
            message: "unsupported tensor element type".into(),
        })
    }

    /// BarChart abscissa (bin centres) at `step`, if logged.
    pub fn bar_chart_abscissa_at(&self, entity: &str, step: i64) -> Result<Vec<f64>, ReadError> {
        let component = rerun::BarChart::descriptor_abscissa().component;
        let tensors: Vec<rerun::components::TensorData> =
            self.latest_at(entity, component, step)?;
        tensors
            .first()
            .and_then(|t| tensor_values(&t.0))
            .ok_or_else(|| no_data(entity, component, Some(step)))
    }

    /// LineStrips3D at `step`.
    pub fn line_strips_at(&self, entity: &str, step: i64) -> Result<Vec<Vec<[f32; 3]>>, ReadError> {
        let strips: Vec<rerun::components::LineStrip3D> = self.latest_at(
            entity,
            rerun::LineStrips3D::descriptor_strips().component,
            step,
        )?;
        Ok(strips
            .into_iter()
            .map(|s| s.0.into_iter().map(|p| p.0).collect())
            .collect())
    }

    /// Arrows3D at `step`.
    pub fn arrows_at(&self, entity: &str, step: i64) -> Result<Arrows, ReadError> {
        let vectors: Vec<rerun::components::Vector3D> = self.latest_at(
            entity,
            rerun::Arrows3D::descriptor_vectors().component,
            step,
        )?;
        let origins: Vec<rerun::components::Position3D> = self
            .latest_at(
                entity,
                rerun::Arrows3D::descriptor_origins().component,
                step,
            )
            .unwrap_or_default();
        Ok(Arrows {
            origins: origins.iter().map(|p| p.0.0).collect(),
            vectors: vectors.iter().map(|v| v.0.0).collect(),
        })
    }

    /// The text of a (static) TextDocument.
    pub fn text_document(&self, entity: &str) -> Result<String, ReadError> {
        let texts: Vec<rerun::components::Text> = self.latest_at(
            entity,
            rerun::TextDocument::descriptor_text().component,
            i64::MAX,
        )?;
        Ok(texts
            .first()
            .map(|t| t.as_str().to_owned())
            .unwrap_or_default())
    }

    /// The legend name of a series (static SeriesLines), if logged.
    pub fn series_name(&self, entity: &str) -> Option<String> {
        let names: Vec<rerun::components::Name> = self
            .latest_at(
                entity,
                rerun::SeriesLines::descriptor_names().component,
                i64::MAX,
            )
            .ok()?;
        names.first().map(|n| n.as_str().to_owned())
    }

    /// Every line of the TextLog at `entity` (usually [`layout::LOG`]), in order.
    pub fn text_log(&self, entity: &str) -> Result<Vec<LogLine>, ReadError> {
        let text_c = rerun::TextLog::descriptor_text().component;
        let level_c = rerun::TextLog::descriptor_level().component;
        let mut lines = Vec::new();
        for chunk in self.chunks_or_err(entity)? {
            let steps = step_column(chunk).unwrap_or_else(|| vec![i64::MIN; chunk.num_rows()]);
            let texts = read_column::<rerun::components::Text>(chunk, text_c, entity)?;
            let levels = if chunk.components().contains_component(level_c) {
                read_column::<rerun::components::TextLogLevel>(chunk, level_c, entity)?
            } else {
                vec![None; chunk.num_rows()]
            };
            for (((row_id, step), text), level) in chunk.row_ids().zip(steps).zip(texts).zip(levels)
            {
                if let Some(text) = text.and_then(|t| t.into_iter().next()) {
                    let level = level
                        .and_then(|l| l.into_iter().next())
                        .map(|l| l.as_str().to_owned())
                        .unwrap_or_default();
                    lines.push((
                        (step, row_id),
                        LogLine {
                            step,
                            level,
                            text: text.as_str().to_owned(),
                        },
                    ));
                }
            }
        }
        lines.sort_by_key(|(k, _)| *k);
        Ok(lines.into_iter().map(|(_, l)| l).collect())
    }

    /// The default blueprint sent with the recording, if any.
    pub fn blueprint(&self) -> Option<BlueprintInfo> {
        use rerun::external::re_sdk_types::blueprint::archetypes::ViewBlueprint;
        use rerun::external::re_sdk_types::blueprint::components::{ViewClass, ViewOrigin};
        let store = self.blueprint.as_ref()?;
        let class_c = ViewBlueprint::descriptor_class_identifier().component;
        let name_c = ViewBlueprint::descriptor_display_name().component;
        let origin_c = ViewBlueprint::descriptor_space_origin().component;
        // Only the views of the last blueprint sent (a file holds one per edition).
        let edition = |c: &Chunk| c.row_ids().map(super::blueprint::edition_of).max();
        let latest = store
            .iter_physical_chunks()
            .filter_map(|c| edition(c.as_ref()))
            .max();
        let mut views = Vec::new();
        for chunk in store.iter_physical_chunks() {
            if !chunk.components().contains_component(class_c) || edition(chunk.as_ref()) != latest
            {
                continue;
            }
            let first = |c| chunk.components().get_array(c).filter(|a| !a.is_empty());
            let class = first(class_c)
                .and_then(|a| ViewClass::from_arrow(a.values().as_ref()).ok())
                .and_then(|v| v.into_iter().next())
                .map(|c| c.as_str().to_owned())
                .unwrap_or_default();
            let name = first(name_c)
                .and_then(|a| rerun::components::Name::from_arrow(a.values().as_ref()).ok())
                .and_then(|v| v.into_iter().next())
                .map(|n| n.as_str().to_owned())
                .unwrap_or_default();
            let origin = first(origin_c)
                .and_then(|a| ViewOrigin::from_arrow(a.values().as_ref()).ok())
                .and_then(|v| v.into_iter().next())
                .map(|o| o.to_string())
                .unwrap_or_default();
            views.push((class, name, origin));
        }
        views.sort();
        Some(BlueprintInfo {
            store: store.id().recording_id().to_string(),
            chunks: store.num_physical_chunks(),
            views,
        })
    }
}

/// The `step` of every row, or `None` for a chunk without that timeline.
fn step_column(chunk: &Chunk) -> Option<Vec<i64>> {
    chunk
        .timelines()
        .get(&rerun::TimelineName::from_static_str(layout::TIMELINE_STEP))
        .map(|c| c.times_raw().to_vec())
}

fn no_data(entity: &str, component: ComponentIdentifier, step: Option<i64>) -> ReadError {
    ReadError::NoData {
        entity: entity.to_owned(),
        component: component.to_string(),
        step,
    }
}

/// The batches of `component`, one per row (`None` where the row has none).
fn read_column<C: Loggable>(
    chunk: &Chunk,
    component: ComponentIdentifier,
    entity: &str,
) -> Result<Vec<Option<Vec<C>>>, ReadError> {
    let Some(list) = chunk.components().get_array(component) else {
        return Ok(vec![None; chunk.num_rows()]);
    };
    let bad = |message: String| ReadError::BadData {
        entity: entity.to_owned(),
        component: component.to_string(),
        message,
    };
    let values = C::from_arrow(list.values().as_ref()).map_err(|e| bad(e.to_string()))?;
    split_rows(list, values).ok_or_else(|| bad("offsets out of range".into()))
}

fn split_rows<C: Clone>(list: &ListArray, values: Vec<C>) -> Option<Vec<Option<Vec<C>>>> {
    let offsets = list.value_offsets();
    (0..list.len())
        .map(|i| {
            if list.is_null(i) {
                return Some(None);
            }
            let (a, b) = (
                usize::try_from(offsets[i]).ok()?,
                usize::try_from(offsets[i + 1]).ok()?,
            );
            values.get(a..b).map(|s| Some(s.to_vec()))
        })
        .collect()
}

/// The elements of a 1-D tensor as f64.
fn tensor_values(t: &rerun::datatypes::TensorData) -> Option<Vec<f64>> {
    use rerun::datatypes::TensorBuffer as B;
    Some(match &t.buffer {
        B::F64(v) => v.to_vec(),
        B::F32(v) => v.iter().map(|x| f64::from(*x)).collect(),
        B::I64(v) => v.iter().map(|x| *x as f64).collect(),
        B::I32(v) => v.iter().map(|x| f64::from(*x)).collect(),
        B::U64(v) => v.iter().map(|x| *x as f64).collect(),
        B::U32(v) => v.iter().map(|x| f64::from(*x)).collect(),
        B::U16(v) => v.iter().map(|x| f64::from(*x)).collect(),
        B::U8(v) => v.iter().map(|x| f64::from(*x)).collect(),
        _ => return None,
    })
}

/// Every sample of a Scalars entity in the file at `path` as (step, value).
pub fn scalar_series(path: &Path, entity: &str) -> Result<Vec<(i64, f64)>, ReadError> {
    Recording::open(path)?.scalar_series(entity)
}

/// Points3D of `entity` at `step` (latest-at) in the file at `path`.
pub fn points_at(path: &Path, entity: &str, step: i64) -> Result<Points, ReadError> {
    Recording::open(path)?.points_at(entity, step)
}

/// BarChart values of `entity` at `step` (latest-at) in the file at `path`.
pub fn bar_chart_at(path: &Path, entity: &str, step: i64) -> Result<Vec<f64>, ReadError> {
    Recording::open(path)?.bar_chart_at(entity, step)
}

/// Every entity of the file at `path`.
pub fn entities(path: &Path) -> Result<Vec<EntityInfo>, ReadError> {
    Ok(Recording::open(path)?.entities())
}

/// The default blueprint of the file at `path`, if any.
pub fn blueprint(path: &Path) -> Result<Option<BlueprintInfo>, ReadError> {
    Ok(Recording::open(path)?.blueprint())
}
