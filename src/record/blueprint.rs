//! The default blueprint sent with every recording.
//!
//! rerun 0.36's Rust blueprint API (`rerun::blueprint::Blueprint`) exists,
//! but it names every container and view with a random UUID, iterates view
//! properties in `HashMap` order and stamps rows with wall-clock ids, so the
//! same run would give different files. This module builds the same thing
//! the official API builds — `ContainerBlueprint`, `ViewBlueprint`,
//! `ViewContents`, `ViewportBlueprint` and view properties logged to a
//! blueprint store on the `blueprint` timeline at 0 — with ids counted from
//! fixed seeds, and sends it with `RecordingStream::send_blueprint` (made
//! active and default).
//!
//! The blueprint is built from the entities logged so far, so no view is
//! empty. The recorder sends it after the first frame (the scenario's
//! diagnostics plan has then logged its entities), again at the first frame
//! after one that logged new entities (long-term profiles, ...), and at the
//! end; a live viewer or a cut-short file thus opens in this layout:
//! - left: the 3-D view of `/world` (flow, walls, cell, intruder path and
//!   force) above tabs with `/log`, `/scenario` and `/scenario/derived`;
//! - right, top: one tab per scalar group (intruder, energy, walls, flow,
//!   run), each a grid of time series; series sharing a plot title
//!   ([`super::layout::ScalarSeries::plot`]) share a plot;
//! - right, bottom: tabs of tensor and bar-chart grids: a family's own first
//!   (velocity maps, profiles over height, per-species profiles), then the
//!   profiles, the long-term profiles, the coarse-grained profiles
//!   (`/profiles/cg`), the histograms and the scalograms.
//!   The scalar tabs also put a family's own first (rise, segregation).

use super::RecordError;
use super::chunks::IdSource;
use super::layout::{self, scalar};
use super::trail::CellBounds;
use rerun::external::re_sdk_types::blueprint::archetypes::{
    ContainerBlueprint, EyeControls3D, PanelBlueprint, TimePanelBlueprint, ViewBlueprint,
    ViewContents, ViewportBlueprint,
};
use rerun::external::re_sdk_types::blueprint::components::{
    ActiveTab, AutoLayout, AutoViews, ColumnShare, ContainerKind, Eye3DKind, IncludedContent,
    PanelState, PlayState, QueryExpression, RootContainer, RowShare, TimelineName, ViewClass,
};
use rerun::external::uuid::Uuid;
use rerun::log::LogMsg;
use rerun::{AsComponents, EntityPath, StoreId, StoreKind, TimePoint, Timeline};
use std::collections::BTreeMap;

/// What was logged to an entity, as far as the blueprint cares.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum EntityKind {
    /// Scalars time series.
    Scalars,
    /// BarChart.
    BarChart,
    /// Tensor (e.g. a wavelet scalogram), shown in a tensor view.
    Tensor,
    /// TextDocument.
    TextDocument,
    /// TextLog.
    TextLog,
    /// Anything shown in the 3-D view.
    Spatial,
}

/// Which axis points up in the 3-D view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UpAxis {
    /// Couette cell: look along z at the shear (x-y) plane, y up.
    Y,
    /// Annulus slice with gravity: z up.
    Z,
}

/// Everything the blueprint is built from.
pub struct BlueprintInput<'a> {
    /// Logged entities and what they hold.
    pub entities: &'a BTreeMap<String, EntityKind>,
    /// Cell, for the 3-D camera.
    pub cell: Option<CellBounds>,
    /// Up axis of the 3-D view.
    pub up: UpAxis,
}

/// A container or a view of the layout tree.
enum Node {
    Container {
        id: Uuid,
        kind: ContainerKind,
        name: Option<String>,
        children: Vec<Node>,
        shares: Vec<f32>,
    },
    View {
        id: Uuid,
        class: &'static str,
        name: String,
        origin: String,
        contents: Vec<String>,
        eye: Option<Box<EyeControls3D>>,
    },
}

impl Node {
    fn path(&self) -> String {
        match self {
            Self::Container { id, .. } => format!("container/{id}"),
            Self::View { id, .. } => format!("view/{id}"),
        }
    }
}

/// Deterministic UUIDs for containers and views.
struct Uuids(u128);

impl Uuids {
    fn next(&mut self) -> Uuid {
        self.0 += 1;
        Uuid::from_u128(self.0)
    }
}

struct Tree {
    uuids: Uuids,
}

impl Tree {
    fn container(
        &mut self,
        kind: ContainerKind,
        name: Option<&str>,
        children: Vec<Node>,
        shares: &[f32],
    ) -> Node {
        Node::Container {
            id: self.uuids.next(),
            kind,
            name: name.map(str::to_owned),
            children,
            shares: shares.to_vec(),
        }
    }

    fn view(
        &mut self,
        class: &'static str,
        name: &str,
        origin: &str,
        contents: Vec<String>,
    ) -> Node {
        Node::View {
            id: self.uuids.next(),
            class,
            name: name.to_owned(),
            origin: origin.to_owned(),
            contents,
            eye: None,
        }
    }

    /// A tabs container, or the only child itself; `None` when empty.
    fn tabs(&mut self, children: Vec<Node>) -> Option<Node> {
        match children.len() {
            0 => None,
            1 => children.into_iter().next(),
            _ => Some(self.container(ContainerKind::Tabs, None, children, &[])),
        }
    }
}

/// Plots of a tab: (title, entities).
type Plots = Vec<(String, Vec<String>)>;

/// The layout tree for `input`: the left column beside the right one
/// (time series above bar charts), as in the module doc.
fn layout_tree(input: &BlueprintInput<'_>, tree: &mut Tree) -> Node {
    let left = left_column(input, tree);
    let series = series_tabs(input, tree);
    let bars = bar_tabs(input, tree);
    let right_parts: Vec<Node> = [tree.tabs(series), tree.tabs(bars)]
        .into_iter()
        .flatten()
        .collect();
    let right = match right_parts.len() {
        0 => None,
        1 => right_parts.into_iter().next(),
        _ => Some(tree.container(ContainerKind::Vertical, None, right_parts, &[1.0, 1.0])),
    };
    match right {
        Some(right) => tree.container(
            ContainerKind::Horizontal,
            None,
            vec![left, right],
            &[1.0, 1.2],
        ),
        None => tree.container(ContainerKind::Horizontal, None, vec![left], &[]),
    }
}

/// The logged entities of `kind` whose paths start with `prefix`, in path order.
fn entities_of(input: &BlueprintInput<'_>, kind: EntityKind, prefix: &str) -> Vec<String> {
    input
        .entities
        .iter()
        .filter(|(path, k)| **k == kind && path.starts_with(prefix))
        .map(|(path, _)| path.clone())
        .collect()
}

/// A 3-D view of `/world` with the camera of [`eye_for`] when the cell is known.
fn view_3d(input: &BlueprintInput<'_>, tree: &mut Tree, name: &str, contents: Vec<String>) -> Node {
    let mut view = tree.view("3D", name, layout::WORLD, contents);
    if let (Node::View { eye, .. }, Some(cell)) = (&mut view, input.cell) {
        *eye = Some(Box::new(eye_for(cell, input.up)));
    }
    view
}

/// Left: the 3-D view above the texts; with intruders, a second 3-D view
/// of the cell with only the walls and the intruder path and force, which
/// the flow spheres would hide.
fn left_column(input: &BlueprintInput<'_>, tree: &mut Tree) -> Node {
    let world = view_3d(input, tree, "Flow", vec!["$origin/**".into()]);
    let texts = text_views(input, tree);
    let mut scenes = vec![world];
    let mut shares = vec![3.0];
    if input.entities.contains_key(layout::INTRUDER_PATH) {
        let contents = [
            layout::CELL.to_owned(),
            layout::FLOOR.to_owned(),
            format!("{}/**", layout::WORLD_WALLS),
            format!("{}/**", layout::WORLD_INTRUDER),
        ]
        .into();
        scenes.push(view_3d(input, tree, "Intruder path", contents));
        shares = vec![2.0, 2.0];
    }
    if let Some(texts) = tree.tabs(texts) {
        scenes.push(texts);
        shares.push(1.0);
    }
    if scenes.len() == 1 {
        scenes.remove(0)
    } else {
        tree.container(ContainerKind::Vertical, None, scenes, &shares)
    }
}

/// The views of `/log`, `/scenario` and `/scenario/derived`, those logged.
fn text_views(input: &BlueprintInput<'_>, tree: &mut Tree) -> Vec<Node> {
    let mut texts = Vec::new();
    if input.entities.get(layout::LOG) == Some(&EntityKind::TextLog) {
        texts.push(tree.view("TextLog", "Log", layout::LOG, vec!["$origin".into()]));
    }
    for (path, name) in [
        (layout::SCENARIO, "Scenario"),
        (layout::SCENARIO_DERIVED, "Derived quantities"),
    ] {
        if input.entities.get(path) == Some(&EntityKind::TextDocument) {
            texts.push(tree.view("TextDocument", name, path, vec!["$origin".into()]));
        }
    }
    texts
}

/// The logged scalar series by group (in [`scalar::GROUPS`] order, unknown
/// groups last), each group's series gathered by plot title.
fn scalar_groups(input: &BlueprintInput<'_>) -> BTreeMap<usize, (String, Plots)> {
    let mut groups: BTreeMap<usize, (String, Plots)> = BTreeMap::new();
    for path in entities_of(input, EntityKind::Scalars, layout::SCALARS) {
        let group = scalar::group_of(&path);
        let order = scalar::GROUPS
            .iter()
            .position(|g| *g == group)
            .unwrap_or(scalar::GROUPS.len());
        let plot = scalar::find(&path).map_or_else(
            || path.trim_start_matches("/scalars/").to_owned(),
            |s| s.plot.to_owned(),
        );
        let plots = &mut groups
            .entry(order)
            .or_insert_with(|| (group.to_owned(), Vec::new()))
            .1;
        match plots.iter_mut().find(|(title, _)| *title == plot) {
            Some((_, members)) => members.push(path),
            None => plots.push((plot, vec![path])),
        }
    }
    groups
}

/// Right, top: time series, one grid tab per group; documented series in
/// the order of the layout table, then the others.
fn series_tabs(input: &BlueprintInput<'_>, tree: &mut Tree) -> Vec<Node> {
    let mut series_tabs = Vec::new();
    for (_, (group, mut plots)) in scalar_groups(input) {
        plots.sort_by_key(|(_, members)| {
            scalar::ALL
                .iter()
                .position(|s| members.iter().any(|m| m == s.path))
                .unwrap_or(scalar::ALL.len())
        });
        let views: Vec<Node> = plots
            .into_iter()
            .map(|(title, members)| tree.view("TimeSeries", &title, layout::SCALARS, members))
            .collect();
        series_tabs.push(tree.container(ContainerKind::Grid, Some(&group), views, &[]));
    }
    series_tabs
}

/// Right, bottom: the velocity maps, a grid tab per bar-chart group (see
/// [`bar_groups`]), then the scalograms.
fn bar_tabs(input: &BlueprintInput<'_>, tree: &mut Tree) -> Vec<Node> {
    let bars = entities_of(input, EntityKind::BarChart, "/");
    let maps_prefix = format!("{}/", layout::MAPS);
    let (maps, scalograms): (Vec<String>, Vec<String>) =
        entities_of(input, EntityKind::Tensor, "/")
            .into_iter()
            .partition(|p| p.starts_with(&maps_prefix));
    let mut bar_tabs: Vec<Node> = tensor_grid(tree, "Velocity maps", &maps)
        .into_iter()
        .collect();
    bar_tabs.extend(
        bar_groups(&bars)
            .into_iter()
            .filter_map(|(name, members)| bar_grid(tree, &name, members)),
    );
    bar_tabs.extend(tensor_grid(tree, "Scalograms", &scalograms));
    bar_tabs
}

/// The bar charts by tab, a family's own first: profiles over height, and
/// per-species profiles (by species name); then the gap profiles, the
/// long-term profiles, the coarse-grained profiles and the others (histograms).
fn bar_groups(bars: &[String]) -> Vec<(String, Vec<String>)> {
    let profile_prefix = format!("{}/", layout::PROFILES);
    let long_term_prefix = format!("{}/{}/", layout::PROFILES, layout::PROFILES_LONG_TERM);
    let height_prefix = format!("{}/", layout::HEIGHT_PROFILES);
    let cg_prefix = format!("{}/", layout::cg::ROOT);
    let select = |keep: &dyn Fn(&String) -> bool| -> Vec<String> {
        bars.iter().filter(|p| keep(p)).cloned().collect()
    };
    let mut groups = vec![(
        "Height profiles".to_owned(),
        select(&|p| p.starts_with(&height_prefix)),
    )];
    let mut species: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for p in bars
        .iter()
        .filter(|p| p.starts_with(&profile_prefix) && !p.starts_with(&long_term_prefix))
        .filter(|p| !p.starts_with(&cg_prefix) && p.matches('/').count() == 3)
    {
        let name = p.split('/').nth(2).unwrap_or_default().to_owned();
        species.entry(name).or_default().push(p.clone());
    }
    groups.extend(
        species
            .into_iter()
            .map(|(name, members)| (format!("{name} profiles"), members)),
    );
    groups.push((
        "Profiles".to_owned(),
        select(&|p| p.starts_with(&profile_prefix) && p.matches('/').count() == 2),
    ));
    groups.push((
        "Long-term profiles".to_owned(),
        select(&|p| p.starts_with(&long_term_prefix)),
    ));
    groups.push((
        "Coarse-grained profiles".to_owned(),
        select(&|p| p.starts_with(&cg_prefix)),
    ));
    groups.push((
        "Histograms".to_owned(),
        select(&|p| !p.starts_with(&profile_prefix) && !p.starts_with(&height_prefix)),
    ));
    groups
}

/// Position of a profile quantity in [`layout::profile::ALL`] (or, for a
/// coarse-grained one, in [`layout::cg::ALL`]; unknown last).
fn profile_rank(path: &str) -> usize {
    let q = path.rsplit('/').next().unwrap_or_default();
    let all: &[&str] = if is_cg(path) {
        &layout::cg::ALL
    } else {
        &layout::profile::ALL
    };
    all.iter().position(|a| *a == q).unwrap_or(all.len())
}

/// Whether `path` is a coarse-grained profile.
fn is_cg(path: &str) -> bool {
    path.strip_prefix(layout::cg::ROOT)
        .is_some_and(|rest| rest.starts_with('/'))
}

/// Plot title of the bar chart at `path` (its last segment spelled out when unknown).
fn bar_title(path: &str) -> String {
    let q = path.rsplit('/').next().unwrap_or(path);
    let known = if is_cg(path) {
        layout::cg::title(q)
    } else {
        layout::profile::title(q)
    };
    known.map_or_else(|| q.replace('_', " "), str::to_owned)
}

/// A grid of bar charts named `name`, in profile order; `None` when empty.
fn bar_grid(tree: &mut Tree, name: &str, mut members: Vec<String>) -> Option<Node> {
    if members.is_empty() {
        return None;
    }
    members.sort_by_key(|p| (profile_rank(p), p.clone()));
    let views: Vec<Node> = members
        .iter()
        .map(|p| tree.view("BarChart", &bar_title(p), p, vec!["$origin".into()]))
        .collect();
    Some(tree.container(ContainerKind::Grid, Some(name), views, &[]))
}

/// A tab `name` of tensor views (velocity maps, scalograms); `None` when empty.
fn tensor_grid(tree: &mut Tree, name: &str, tensors: &[String]) -> Option<Node> {
    if tensors.is_empty() {
        return None;
    }
    let views: Vec<Node> = tensors
        .iter()
        .map(|p| {
            let title = p.rsplit('/').next().unwrap_or(p).replace('_', " ");
            tree.view("Tensor", &title, p, vec!["$origin".into()])
        })
        .collect();
    Some(tree.container(ContainerKind::Grid, Some(name), views, &[]))
}

/// A camera looking at the whole cell: along -z at the shear plane (y up),
/// or along -x at the y-z plane with z up.
fn eye_for(cell: CellBounds, up: UpAxis) -> EyeControls3D {
    let c: [f32; 3] = std::array::from_fn(|k| ((cell.lo[k] + cell.hi[k]) * 0.5) as f32);
    let l: [f32; 3] = std::array::from_fn(|k| (cell.hi[k] - cell.lo[k]) as f32);
    let reach = l[0].max(l[1]).max(l[2]);
    let (position, eye_up) = match up {
        UpAxis::Y => (
            [c[0] + 0.3 * reach, c[1] + 0.35 * reach, c[2] + 1.25 * reach],
            [0.0, 1.0, 0.0],
        ),
        // Along -x, at the y-z plane of the secondary flow, from a little above.
        UpAxis::Z => (
            [c[0] + 1.5 * reach, c[1] + 0.25 * reach, c[2] + 0.5 * reach],
            [0.0, 0.0, 1.0],
        ),
    };
    EyeControls3D::new()
        .with_kind(Eye3DKind::Orbital)
        .with_position(position)
        .with_look_target(c)
        .with_eye_up(eye_up)
}

/// The blueprint store's messages (store info first) and its activation
/// command. `edition` counts the blueprints sent before this one: its row
/// ids and UUIDs start at `edition << 32` (see [`edition_of`]), so a later
/// blueprint overrides an earlier one and never shares its ids.
pub fn blueprint_messages(
    recording_store: &StoreId,
    store_source: rerun::external::re_log_types::StoreSource,
    seed: u64,
    edition: u64,
    input: &BlueprintInput<'_>,
) -> Result<
    (
        Vec<LogMsg>,
        rerun::external::re_log_types::BlueprintActivationCommand,
    ),
    RecordError,
> {
    use rerun::external::re_log_types::{BlueprintActivationCommand, SetStoreInfo, StoreInfo};

    let store_id = StoreId::new(
        StoreKind::Blueprint,
        recording_store.application_id().clone(),
        format!("{}-blueprint", recording_store.recording_id()),
    );
    let mut ids = IdSource::starting_at(seed, edition << 32);
    let mut msgs = vec![LogMsg::SetStoreInfo(SetStoreInfo {
        row_id: ids.store_info_tuid(),
        info: StoreInfo::new(store_id.clone(), store_source),
    })];
    let mut tree = Tree {
        uuids: Uuids((u128::from(seed) << 64) | (u128::from(edition) << 32)),
    };
    let root = layout_tree(input, &mut tree);

    let mut rows: Vec<(String, Box<dyn AsComponents>)> = Vec::new();
    emit_node(&root, &mut rows);
    let root_id = match &root {
        Node::Container { id, .. } | Node::View { id, .. } => *id,
    };
    rows.push((
        "viewport".into(),
        Box::new(
            ViewportBlueprint::new()
                .with_root_container(RootContainer(root_id.into()))
                .with_auto_layout(AutoLayout(false.into()))
                .with_auto_views(AutoViews(false.into())),
        ),
    ));
    rows.push((
        "time_panel".into(),
        Box::new(
            TimePanelBlueprint::new()
                .with_timeline(TimelineName(layout::TIMELINE_SIM_TIME.into()))
                .with_state(PanelState::Collapsed)
                .with_play_state(PlayState::Following),
        ),
    ));
    // The side panels start collapsed so the views get the whole window.
    for panel in ["blueprint_panel", "selection_panel"] {
        rows.push((
            panel.into(),
            Box::new(PanelBlueprint::new().with_state(PanelState::Collapsed)),
        ));
    }

    let timepoint = TimePoint::default().with(Timeline::new_sequence("blueprint"), 0);
    for (path, archetype) in rows {
        let chunk = rerun::log::Chunk::builder_with_id(ids.chunk(), EntityPath::from(path))
            .with_archetype(ids.row(), timepoint.clone(), archetype.as_ref())
            .build()
            .map_err(RecordError::rerun)?;
        let arrow = chunk.to_arrow_msg().map_err(RecordError::rerun)?;
        msgs.push(LogMsg::ArrowMsg(store_id.clone(), arrow));
    }
    let activation = BlueprintActivationCommand {
        blueprint_id: store_id,
        make_active: true,
        make_default: true,
    };
    Ok((msgs, activation))
}

/// The edition (see [`blueprint_messages`]) a blueprint row id belongs to.
pub fn edition_of(row_id: rerun::log::RowId) -> u64 {
    (row_id.as_u128() as u64) >> 32
}

/// Rows for `node` and its children (children first, as the official API does).
fn emit_node(node: &Node, rows: &mut Vec<(String, Box<dyn AsComponents>)>) {
    match node {
        Node::Container {
            kind,
            name,
            children,
            shares,
            ..
        } => {
            for child in children {
                emit_node(child, rows);
            }
            let mut arch = ContainerBlueprint::new(*kind).with_contents(
                children
                    .iter()
                    .map(|c| IncludedContent(c.path().as_str().into())),
            );
            if let Some(name) = name {
                arch = arch.with_display_name(name.as_str());
            }
            match kind {
                ContainerKind::Horizontal if !shares.is_empty() => {
                    arch = arch.with_col_shares(shares.iter().map(|s| ColumnShare((*s).into())));
                }
                ContainerKind::Vertical if !shares.is_empty() => {
                    arch = arch.with_row_shares(shares.iter().map(|s| RowShare((*s).into())));
                }
                ContainerKind::Tabs => {
                    if let Some(first) = children.first() {
                        arch = arch.with_active_tab(ActiveTab(first.path().as_str().into()));
                    }
                }
                _ => {}
            }
            rows.push((node.path(), Box::new(arch)));
        }
        Node::View {
            class,
            name,
            origin,
            contents,
            eye,
            ..
        } => {
            let path = node.path();
            rows.push((
                format!("{path}/ViewContents"),
                Box::new(ViewContents::new(
                    contents.iter().map(|q| QueryExpression(q.as_str().into())),
                )),
            ));
            rows.push((
                path.clone(),
                Box::new(
                    ViewBlueprint::new(ViewClass((*class).into()))
                        .with_display_name(name.as_str())
                        .with_space_origin(origin.as_str()),
                ),
            ));
            if let Some(eye) = eye {
                rows.push((format!("{path}/EyeControls3D"), eye.clone()));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn views(node: &Node, out: &mut Vec<(String, String, Vec<String>)>) {
        match node {
            Node::Container { children, .. } => {
                assert!(!children.is_empty(), "empty container");
                children.iter().for_each(|c| views(c, out));
            }
            Node::View {
                class,
                origin,
                contents,
                ..
            } => out.push((class.to_string(), origin.clone(), contents.clone())),
        }
    }

    #[test]
    fn every_logged_entity_has_a_view() {
        let mut entities = BTreeMap::new();
        for s in scalar::ALL {
            entities.insert(s.path.to_owned(), EntityKind::Scalars);
        }
        entities.insert("/scalars/extra/thing".into(), EntityKind::Scalars);
        for q in layout::profile::ALL {
            for rel in [
                q.to_owned(),
                layout::long_term(q),
                layout::species_profile("large", q),
            ] {
                entities.insert(layout::profile_path(&rel), EntityKind::BarChart);
            }
        }
        for q in layout::cg::ALL {
            entities.insert(layout::cg::path(q), EntityKind::BarChart);
        }
        for h in [
            layout::HISTOGRAM_COLLISION_ANGLE,
            layout::HISTOGRAM_CONTACTS_UPPER,
            layout::HISTOGRAM_CONTACTS_LOWER,
            layout::HISTOGRAM_ASYMMETRY,
            layout::HISTOGRAM_EVENTS_UPPER,
            layout::HISTOGRAM_EVENTS_LOWER,
            layout::HISTOGRAM_ASYMMETRY_EVENTS,
            layout::HISTOGRAM_CENTRES_Y_STAR,
        ] {
            entities.insert(h.into(), EntityKind::BarChart);
        }
        for q in ["velocity", "long_term/velocity"] {
            entities.insert(layout::height_profile(q), EntityKind::BarChart);
        }
        entities.insert(layout::MAP_YZ_VY.into(), EntityKind::Tensor);
        entities.insert(layout::LOG.into(), EntityKind::TextLog);
        entities.insert(layout::SCENARIO.into(), EntityKind::TextDocument);
        entities.insert(layout::SCENARIO_DERIVED.into(), EntityKind::TextDocument);
        entities.insert(layout::INTRUDER_PATH.into(), EntityKind::Spatial);
        let input = BlueprintInput {
            entities: &entities,
            cell: None,
            up: UpAxis::Y,
        };
        let mut tree = Tree { uuids: Uuids(0) };
        let root = layout_tree(&input, &mut tree);
        let mut found = Vec::new();
        views(&root, &mut found);
        for (path, kind) in &entities {
            let shown = found.iter().any(|(_, origin, contents)| {
                contents.iter().any(|c| c == path)
                    || (origin == path && contents.iter().any(|c| c == "$origin"))
                    || (*kind == EntityKind::Spatial && origin == layout::WORLD)
            });
            assert!(shown, "{path} has no view");
        }
        let intruder_plots = found
            .iter()
            .filter(|(c, _, m)| c == "TimeSeries" && m.iter().any(|p| p.contains("intruder")))
            .count();
        // Intruder tab: Y, Y*, V_y, F_y, contacts; Rise tab: height with the
        // bed, height / bed, intruders at the surface.
        assert_eq!(intruder_plots, 8);
        let wall_plots = found
            .iter()
            .filter(|(c, _, m)| c == "TimeSeries" && m.iter().any(|p| p.contains("/walls/")))
            .collect::<Vec<_>>();
        assert_eq!(wall_plots.len(), 3, "lower and upper share a plot");
        assert!(wall_plots.iter().all(|(_, _, m)| m.len() == 2));
    }
}
