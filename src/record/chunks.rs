//! Deterministic chunk construction.
//!
//! `RecordingStream::log` stamps every row with a wall-clock `RowId` and lets
//! a timer-driven batcher cut chunks, so two identical runs would differ in
//! every chunk. The recorder instead builds its chunks here, with row and
//! chunk ids counted from a fixed origin, and hands them to
//! `RecordingStream::send_chunk`, which forwards them as they are.

use super::RecordError;
use super::layout::{TIMELINE_SIM_TIME, TIMELINE_STEP};
use rerun::log::{Chunk, ChunkId, RowId, TimeColumn};
use rerun::{AsComponents, EntityPath, TimePoint, Timeline};

/// 2025-01-01T00:00:00Z in nanoseconds: the time part of every id.
const ID_ORIGIN_NANOS: u64 = 1_735_689_600_000_000_000;

/// Hands out increasing row and chunk ids, the same for the same sequence of calls.
#[derive(Debug)]
pub struct IdSource {
    nanos: u64,
    next_row: u64,
    next_chunk: u64,
}

impl IdSource {
    /// Ids unique to `salt` (e.g. a hash of the recording id): the salt picks the
    /// time part, so recordings of different scenarios never share ids.
    pub fn new(salt: u64) -> Self {
        Self {
            nanos: ID_ORIGIN_NANOS + (salt % 1_000_000_000),
            next_row: 1,
            next_chunk: 1,
        }
    }

    /// [`Self::new`] with the row and chunk counters starting after `offset`.
    pub fn starting_at(salt: u64, offset: u64) -> Self {
        let mut ids = Self::new(salt);
        ids.next_row += offset;
        ids.next_chunk += offset;
        ids
    }

    /// The next row id.
    pub fn row(&mut self) -> RowId {
        let id = RowId::from_u128(((self.nanos as u128) << 64) | self.next_row as u128);
        self.next_row += 1;
        id
    }

    /// The next chunk id.
    pub fn chunk(&mut self) -> ChunkId {
        let id = ChunkId::from_u128(((self.nanos as u128) << 64) | self.next_chunk as u128);
        self.next_chunk += 1;
        id
    }

    /// A fixed id for the store-info message of this recording.
    pub fn store_info_tuid(&self) -> rerun::external::re_tuid::Tuid {
        rerun::external::re_tuid::Tuid::from_nanos_and_inc(self.nanos, 0)
    }

    /// A one-row chunk of `archetype` at `time` (`None`: static).
    pub fn chunk_of(
        &mut self,
        entity: &str,
        time: Option<FrameTime>,
        archetype: &dyn AsComponents,
    ) -> Result<Chunk, RecordError> {
        let timepoint = time.map_or_else(TimePoint::default, FrameTime::timepoint);
        let chunk_id = self.chunk();
        let row_id = self.row();
        Chunk::builder_with_id(chunk_id, EntityPath::from(entity))
            .with_archetype(row_id, timepoint, archetype)
            .build()
            .map_err(RecordError::rerun)
    }
}

/// A point on both timelines.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameTime {
    /// Step index (`step` timeline).
    pub step: i64,
    /// Simulated time [ns] (`sim_time` timeline).
    pub sim_time_ns: i64,
}

impl FrameTime {
    /// From a step and a simulated time in seconds (rounded to the nanosecond).
    pub fn new(step: u64, sim_time: f64) -> Self {
        Self {
            step: i64::try_from(step).unwrap_or(i64::MAX),
            sim_time_ns: (sim_time * 1e9).round() as i64,
        }
    }

    /// The time point on both timelines.
    pub fn timepoint(self) -> TimePoint {
        TimePoint::default()
            .with(Timeline::new_sequence(TIMELINE_STEP), self.step)
            .with(Timeline::new_duration(TIMELINE_SIM_TIME), self.sim_time_ns)
    }
}

/// Scalar samples of one entity waiting to be sent as one chunk.
#[derive(Debug, Default)]
pub struct ScalarColumn {
    row_ids: Vec<RowId>,
    steps: Vec<i64>,
    sim_times: Vec<i64>,
    values: Vec<f64>,
}

impl ScalarColumn {
    /// Appends one sample.
    pub fn push(&mut self, row_id: RowId, time: FrameTime, value: f64) {
        self.row_ids.push(row_id);
        self.steps.push(time.step);
        self.sim_times.push(time.sim_time_ns);
        self.values.push(value);
    }

    /// No samples waiting.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// The waiting samples as one chunk (columnar, as `send_columns` builds
    /// it, but with our row ids); leaves the column empty.
    pub fn take_chunk(&mut self, chunk_id: ChunkId, entity: &str) -> Result<Chunk, RecordError> {
        let column = std::mem::take(self);
        let timelines = [
            TimeColumn::new_sequence(TIMELINE_STEP, column.steps),
            TimeColumn::new_duration_nanos(TIMELINE_SIM_TIME, column.sim_times),
        ]
        .into_iter()
        .map(|c| (*c.timeline().name(), c))
        .collect();
        let components = rerun::Scalars::new(column.values)
            .columns_of_unit_batches()
            .map_err(RecordError::rerun)?
            .map(|c| (c.descriptor, c.list_array))
            .collect();
        Chunk::from_native_row_ids(
            chunk_id,
            EntityPath::from(entity),
            None,
            &column.row_ids,
            timelines,
            components,
        )
        .map_err(RecordError::rerun)
    }
}
