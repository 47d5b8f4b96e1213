//! Stored maps: uploaded once (`PUT /v1/maps/{id}`), planned on by id.
//!
//! A stored map keeps the map as it was sent (for `GET …?include=map`, and
//! for sessions, which edit a copy of its grid) and, per set of map options
//! (thresholds, robot radius, inflation layer), the planning grid built
//! from it: built on first use, then shared by every plan, batch query and
//! session that names the id, so a plan by id decodes, rasterises and
//! inflates nothing. Everything counts against one byte budget (the map's
//! JSON size plus each planning grid's cells); when room is needed the
//! least recently used maps are evicted, and an evicted id answers like an
//! unknown one. Ids are per owner (API key), as sessions are.

use std::sync::{Arc, Mutex, MutexGuard};

use lru::LruCache;
use sha2::{Digest, Sha256};

use crate::api::map_spec::MapSpec;
use crate::api::maps::{valid_map_id, MapInfo, MapRef};
use crate::api::problem::{ApiError, ErrorCode};
use crate::map::{AnyGrid, MapError, MapLimits, MapOptions, WorkBudget};
use crate::on_dim;

/// Whose map: the sha256 of the caller's API key, `None` without auth.
pub type Owner = Option<[u8; 32]>;

/// Default byte budget of the store (256 MiB).
pub const DEFAULT_MAP_STORE_BYTES: u64 = 256 << 20;

/// Why a store operation was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StoreError {
    /// No map under this id for this owner (never stored, deleted, or
    /// evicted).
    #[error("no stored map {0:?} (never stored, deleted, or evicted to make room): PUT it to /v1/maps/{0}")]
    NotFound(String),
    /// The request named a digest and the stored map has another.
    #[error("stored map {id:?} changed: its digest is now {digest}")]
    Changed {
        /// The id.
        id: String,
        /// The stored map's digest.
        digest: String,
    },
    /// An `If-Match` / `If-None-Match` condition does not hold.
    #[error("precondition failed: {0}")]
    PreconditionFailed(String),
    /// Not a valid id.
    #[error("invalid map id {0:?}: use 1–128 characters from A–Z a–z 0–9 . _ -")]
    InvalidId(String),
    /// The map alone needs more than the whole budget.
    #[error("the map needs {bytes} bytes, more than the map store's whole budget of {budget}")]
    TooLarge {
        /// What it needs.
        bytes: u64,
        /// The budget.
        budget: u64,
    },
    /// The map itself is refused (as `POST /v1/plan` refuses it).
    #[error(transparent)]
    Map(#[from] MapError),
}

impl From<StoreError> for ApiError {
    fn from(e: StoreError) -> Self {
        let code = match &e {
            StoreError::NotFound(_) => ErrorCode::MapNotFound,
            StoreError::Changed { .. } => ErrorCode::MapChanged,
            StoreError::PreconditionFailed(_) => ErrorCode::PreconditionFailed,
            StoreError::InvalidId(_) => ErrorCode::InvalidRequest,
            StoreError::TooLarge { .. } => ErrorCode::MapTooLarge,
            StoreError::Map(m) => return ApiError::from(m.clone()),
        };
        ApiError::new(code, e.to_string())
    }
}

/// An HTTP precondition on the stored map (`If-Match`, `If-None-Match`).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub enum Precondition {
    /// None.
    #[default]
    Always,
    /// `If-Match: *`: the map must exist.
    Exists,
    /// `If-Match: "d1", "d2"`: the map must exist with one of these digests.
    DigestIn(Vec<String>),
    /// `If-None-Match: *`: the map must not exist (create only).
    Absent,
    /// `If-None-Match: "d1", …`: the map must not have one of these digests.
    DigestNotIn(Vec<String>),
}

impl Precondition {
    fn check(&self, current: Option<&str>) -> Result<(), StoreError> {
        let fail = |why: &str| Err(StoreError::PreconditionFailed(why.to_string()));
        match (self, current) {
            (Precondition::Always, _) => Ok(()),
            (Precondition::Exists, None) => fail("If-Match: the map does not exist"),
            (Precondition::DigestIn(_), None) => fail("If-Match: the map does not exist"),
            (Precondition::DigestIn(d), Some(c)) if !d.iter().any(|x| x == c) => {
                fail("If-Match: the stored map has another digest")
            }
            (Precondition::Absent, Some(_)) => fail("If-None-Match: *: the map exists"),
            (Precondition::DigestNotIn(d), Some(c)) if d.iter().any(|x| x == c) => {
                fail("If-None-Match: the stored map has that digest")
            }
            _ => Ok(()),
        }
    }
}

/// A planning grid of a stored map for one set of options.
struct Prepared {
    options: MapOptions,
    grid: Arc<AnyGrid>,
    bytes: u64,
}

struct Entry {
    spec: Arc<MapSpec>,
    info: MapInfo,
    spec_bytes: u64,
    prepared: Vec<Prepared>,
}

impl Entry {
    fn bytes(&self) -> u64 {
        self.spec_bytes + self.prepared.iter().map(|p| p.bytes).sum::<u64>()
    }
}

/// The entries in recency order: a plan, batch or session that resolves
/// an id (and a `PUT`) makes it the most recently used; reading its
/// metadata does not.
struct Inner {
    entries: LruCache<(Owner, String), Entry>,
    bytes: u64,
}

/// The stored maps of a service (see the module docs).
pub struct MapStore {
    inner: Mutex<Inner>,
    budget: u64,
}

impl std::fmt::Debug for MapStore {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MapStore")
            .field("budget", &self.budget)
            .finish()
    }
}

/// Bytes a planning grid holds: a flag per cell, a cost per cell when it
/// has costs, and its component labels (4 bytes a cell).
fn grid_bytes(grid: &AnyGrid) -> u64 {
    let (cells, costs) = on_dim!(grid, g => (g.cell_count(), g.has_costs()));
    cells as u64 * if costs { 6 } else { 5 }
}

/// Builds a stored map's planning grid, with what every plan on it would
/// otherwise recompute (the free cells' count and bounds, the connected
/// components the reachability check looks up) done once, here.
fn build(
    spec: &MapSpec,
    options: &MapOptions,
    limits: &MapLimits,
    budget: &WorkBudget,
) -> Result<Arc<AnyGrid>, StoreError> {
    let grid = spec.to_grid_within(options, limits, budget)?;
    on_dim!(&grid, g => warm(g));
    Ok(Arc::new(grid))
}

fn warm<const D: usize>(g: &crate::map::Grid<D>) {
    g.blocked_count();
    g.free_world_bounds();
    g.components();
}

fn format_name(spec: &MapSpec) -> &'static str {
    match spec {
        MapSpec::Grid(_) => "grid",
        MapSpec::OccupancyGrid(_) => "occupancy_grid",
        MapSpec::Costmap(_) => "costmap",
        MapSpec::Image(_) => "image",
        MapSpec::Obstacles(_) => "obstacles",
        MapSpec::Stored(_) => "stored",
    }
}

impl MapStore {
    /// An empty store holding at most `budget` bytes.
    pub fn new(budget: u64) -> Self {
        Self {
            inner: Mutex::new(Inner {
                entries: LruCache::unbounded(),
                bytes: 0,
            }),
            budget,
        }
    }

    fn lock(&self) -> MutexGuard<'_, Inner> {
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Stores `spec` under `id` for `owner` (replacing what was there when
    /// `condition` allows), after building its planning grid with the
    /// default options, which also checks the map. Returns its metadata
    /// and whether it was new.
    ///
    /// # Errors
    /// [`StoreError::InvalidId`], [`StoreError::PreconditionFailed`],
    /// [`StoreError::TooLarge`], and [`StoreError::Map`] for a map
    /// `POST /v1/plan` would refuse (a stored reference included).
    pub fn put(
        &self,
        owner: Owner,
        id: &str,
        spec: MapSpec,
        condition: &Precondition,
        limits: &MapLimits,
        budget: &WorkBudget,
    ) -> Result<(MapInfo, bool), StoreError> {
        if !valid_map_id(id) {
            return Err(StoreError::InvalidId(id.to_string()));
        }
        if matches!(spec, MapSpec::Stored(_)) {
            return Err(StoreError::Map(MapError::Invalid(
                "a stored map cannot be a reference to another one; send the map itself".into(),
            )));
        }
        // Check the condition first (cheap), again before inserting.
        condition.check(
            self.lock()
                .entries
                .get(&(owner, id.to_string()))
                .map(|e| e.info.digest.as_str()),
        )?;
        let json = serde_json::to_vec(&spec).map_err(|e| {
            StoreError::Map(MapError::Invalid(format!("map does not serialise: {e}")))
        })?;
        let digest = hex(&Sha256::digest(&json));
        let options = MapOptions::default();
        let grid = build(&spec, &options, limits, budget)?;
        let info = info_of(id, &spec, &grid, digest);
        let mut entry = Entry {
            spec: Arc::new(spec),
            info,
            spec_bytes: json.len() as u64,
            prepared: vec![Prepared {
                options,
                bytes: grid_bytes(&grid),
                grid,
            }],
        };
        let bytes = entry.bytes();
        if bytes > self.budget {
            return Err(StoreError::TooLarge {
                bytes,
                budget: self.budget,
            });
        }
        let mut inner = self.lock();
        let key = (owner, id.to_string());
        condition.check(inner.entries.peek(&key).map(|e| e.info.digest.as_str()))?;
        entry.info.bytes = bytes;
        let info = entry.info.clone();
        let created = match inner.entries.put(key.clone(), entry) {
            Some(old) => {
                inner.bytes -= old.bytes();
                false
            }
            None => true,
        };
        inner.bytes += bytes;
        evict(&mut inner, self.budget, &key);
        Ok((info, created))
    }

    /// The metadata of a stored map.
    ///
    /// # Errors
    /// [`StoreError::NotFound`].
    pub fn info(&self, owner: Owner, id: &str) -> Result<MapInfo, StoreError> {
        let inner = self.lock();
        let entry = inner
            .entries
            .peek(&(owner, id.to_string()))
            .ok_or_else(|| StoreError::NotFound(id.to_string()))?;
        Ok(entry.info.clone())
    }

    /// The metadata and the map as stored.
    ///
    /// # Errors
    /// [`StoreError::NotFound`].
    pub fn get(&self, owner: Owner, id: &str) -> Result<(MapInfo, Arc<MapSpec>), StoreError> {
        let inner = self.lock();
        let entry = inner
            .entries
            .peek(&(owner, id.to_string()))
            .ok_or_else(|| StoreError::NotFound(id.to_string()))?;
        Ok((entry.info.clone(), entry.spec.clone()))
    }

    /// Removes a stored map when `condition` holds.
    ///
    /// # Errors
    /// [`StoreError::NotFound`], [`StoreError::PreconditionFailed`].
    pub fn delete(
        &self,
        owner: Owner,
        id: &str,
        condition: &Precondition,
    ) -> Result<(), StoreError> {
        let mut inner = self.lock();
        let key = (owner, id.to_string());
        let digest = inner.entries.peek(&key).map(|e| e.info.digest.clone());
        let Some(digest) = digest else {
            return Err(StoreError::NotFound(id.to_string()));
        };
        condition.check(Some(&digest))?;
        if let Some(old) = inner.entries.pop(&key) {
            inner.bytes -= old.bytes();
        }
        Ok(())
    }

    /// The owner's stored maps, by id.
    pub fn list(&self, owner: Owner) -> Vec<MapInfo> {
        let inner = self.lock();
        let mut out: Vec<MapInfo> = inner
            .entries
            .iter()
            .filter(|((o, _), _)| *o == owner)
            .map(|(_, e)| e.info.clone())
            .collect();
        out.sort_by(|a, b| a.id.cmp(&b.id));
        out
    }

    /// The stored map `r` names and its planning grid under `options`,
    /// built now (outside the lock) if no plan used these options yet.
    ///
    /// # Errors
    /// [`StoreError::NotFound`], [`StoreError::Changed`] when `r` names
    /// another digest, [`StoreError::Map`] when building the grid fails
    /// (e.g. out of time).
    pub fn resolve(
        &self,
        owner: Owner,
        r: &MapRef,
        options: &MapOptions,
        limits: &MapLimits,
        budget: &WorkBudget,
    ) -> Result<(Arc<MapSpec>, Arc<AnyGrid>), StoreError> {
        let key = (owner, r.id.clone());
        let (spec, digest) = {
            let mut inner = self.lock();
            let entry = inner
                .entries
                .get_mut(&key)
                .ok_or_else(|| StoreError::NotFound(r.id.clone()))?;
            if let Some(want) = &r.digest {
                if *want != entry.info.digest {
                    return Err(StoreError::Changed {
                        id: r.id.clone(),
                        digest: entry.info.digest.clone(),
                    });
                }
            }
            if let Some(p) = entry.prepared.iter().find(|p| p.options == *options) {
                return Ok((entry.spec.clone(), p.grid.clone()));
            }
            (entry.spec.clone(), entry.info.digest.clone())
        };
        let grid = build(&spec, options, limits, budget)?;
        let mut inner = self.lock();
        // Keep it only if the map was not replaced or removed meanwhile.
        if let Some(entry) = inner.entries.peek_mut(&key) {
            if entry.info.digest == digest && !entry.prepared.iter().any(|p| p.options == *options)
            {
                let bytes = grid_bytes(&grid);
                entry.prepared.push(Prepared {
                    options: *options,
                    grid: grid.clone(),
                    bytes,
                });
                entry.info.bytes += bytes;
                inner.bytes += bytes;
                evict(&mut inner, self.budget, &key);
            }
        }
        Ok((spec, grid))
    }

    /// Bytes held now.
    pub fn bytes(&self) -> u64 {
        self.lock().bytes
    }
}

/// Evicts least recently used maps other than `keep` until the store fits
/// its budget; then, if `keep` alone is over it, its extra planning grids
/// (all but the first).
fn evict(inner: &mut Inner, budget: u64, keep: &(Owner, String)) {
    // `keep` is the most recently used from here on, so it is the last to go.
    inner.entries.promote(keep);
    while inner.bytes > budget && inner.entries.len() > 1 {
        match inner.entries.pop_lru() {
            Some((_, old)) => inner.bytes -= old.bytes(),
            None => break,
        }
    }
    if inner.bytes > budget {
        if let Some(entry) = inner.entries.peek_mut(keep) {
            while inner.bytes > budget && entry.prepared.len() > 1 {
                if let Some(p) = entry.prepared.pop() {
                    inner.bytes -= p.bytes;
                    entry.info.bytes -= p.bytes;
                }
            }
        }
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn info_of(id: &str, spec: &MapSpec, grid: &AnyGrid, digest: String) -> MapInfo {
    let (dimension, size, resolution, origin, has_costs) = match grid {
        AnyGrid::D2(g) => (
            2,
            g.size().to_vec(),
            g.resolution(),
            g.origin().to_vec(),
            g.has_costs(),
        ),
        AnyGrid::D3(g) => (
            3,
            g.size().to_vec(),
            g.resolution(),
            g.origin().to_vec(),
            g.has_costs(),
        ),
    };
    MapInfo {
        id: id.to_string(),
        digest,
        format: format_name(spec).to_string(),
        dimension,
        size,
        resolution,
        origin,
        frame_id: spec.frame_id().to_string(),
        has_costs,
        bytes: 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn spec(w: usize, value: i8) -> MapSpec {
        serde_json::from_value(
            json!({"format": "grid", "size": [w, 10], "cells": vec![value; w * 10]}),
        )
        .unwrap()
    }

    fn put(
        store: &MapStore,
        owner: Owner,
        id: &str,
        s: MapSpec,
    ) -> Result<(MapInfo, bool), StoreError> {
        store.put(
            owner,
            id,
            s,
            &Precondition::Always,
            &MapLimits::default(),
            &WorkBudget::unlimited(),
        )
    }

    fn resolve(
        store: &MapStore,
        owner: Owner,
        id: &str,
        opts: &MapOptions,
    ) -> Result<Arc<AnyGrid>, StoreError> {
        let r = MapRef {
            id: id.into(),
            digest: None,
        };
        store
            .resolve(
                owner,
                &r,
                opts,
                &MapLimits::default(),
                &WorkBudget::unlimited(),
            )
            .map(|(_, g)| g)
    }

    #[test]
    fn put_get_replace_delete_and_digests() {
        let store = MapStore::new(1 << 20);
        let (info, created) = put(&store, None, "a", spec(10, 0)).unwrap();
        assert!(created);
        assert_eq!(
            (info.dimension, info.size.clone(), info.format.as_str()),
            (2, vec![10, 10], "grid")
        );
        assert_eq!(info.digest.len(), 64);
        // Same content, same digest; other content, another.
        let (again, created) = put(&store, None, "a", spec(10, 0)).unwrap();
        assert!(!created);
        assert_eq!(again.digest, info.digest);
        let (other, _) = put(&store, None, "a", spec(10, 30)).unwrap();
        assert_ne!(other.digest, info.digest);
        assert!(other.has_costs);
        assert_eq!(store.list(None).len(), 1);
        store.delete(None, "a", &Precondition::Always).unwrap();
        assert_eq!(store.info(None, "a"), Err(StoreError::NotFound("a".into())));
        assert_eq!(store.bytes(), 0);
    }

    #[test]
    fn conditions_hold_as_http_says() {
        let store = MapStore::new(1 << 20);
        let lim = MapLimits::default();
        let b = WorkBudget::unlimited();
        assert!(matches!(
            store.put(None, "m", spec(10, 0), &Precondition::Exists, &lim, &b),
            Err(StoreError::PreconditionFailed(_))
        ));
        let (info, _) = store
            .put(None, "m", spec(10, 0), &Precondition::Absent, &lim, &b)
            .unwrap();
        assert!(matches!(
            store.put(None, "m", spec(10, 0), &Precondition::Absent, &lim, &b),
            Err(StoreError::PreconditionFailed(_))
        ));
        let stale = Precondition::DigestIn(vec!["0".repeat(64)]);
        assert!(matches!(
            store.put(None, "m", spec(10, 100), &stale, &lim, &b),
            Err(StoreError::PreconditionFailed(_))
        ));
        let fresh = Precondition::DigestIn(vec![info.digest.clone()]);
        store
            .put(None, "m", spec(10, 100), &fresh, &lim, &b)
            .unwrap();
        assert!(matches!(
            store.delete(None, "m", &fresh),
            Err(StoreError::PreconditionFailed(_))
        ));
    }

    #[test]
    fn a_plan_names_a_digest_and_grids_are_built_once_per_option_set() {
        let store = MapStore::new(1 << 20);
        let (info, _) = put(&store, None, "m", spec(10, 0)).unwrap();
        let d = MapOptions::default();
        let g1 = resolve(&store, None, "m", &d).unwrap();
        let g2 = resolve(&store, None, "m", &d).unwrap();
        assert!(Arc::ptr_eq(&g1, &g2), "the same grid, not rebuilt");
        let inflated = MapOptions {
            robot_radius: 1.0,
            ..d
        };
        let g3 = resolve(&store, None, "m", &inflated).unwrap();
        assert!(!Arc::ptr_eq(&g1, &g3));
        assert_eq!(store.info(None, "m").unwrap().bytes, info.bytes + 500);
        let stale = MapRef {
            id: "m".into(),
            digest: Some("x".into()),
        };
        let e = store
            .resolve(
                None,
                &stale,
                &d,
                &MapLimits::default(),
                &WorkBudget::unlimited(),
            )
            .unwrap_err();
        assert!(matches!(e, StoreError::Changed { .. }));
    }

    #[test]
    fn owners_are_isolated_and_the_least_recently_used_map_is_evicted() {
        let store = MapStore::new(1 << 20);
        put(&store, Some([1; 32]), "m", spec(10, 0)).unwrap();
        assert!(matches!(
            resolve(&store, Some([2; 32]), "m", &MapOptions::default()),
            Err(StoreError::NotFound(_))
        ));
        assert!(store.list(Some([2; 32])).is_empty());
        // A budget for about two 100 × 10 maps.
        let one = put(&MapStore::new(1 << 20), None, "x", spec(100, 0))
            .unwrap()
            .0
            .bytes;
        let store = MapStore::new(2 * one + one / 2);
        put(&store, None, "a", spec(100, 0)).unwrap();
        put(&store, None, "b", spec(100, 0)).unwrap();
        resolve(&store, None, "a", &MapOptions::default()).unwrap(); // a is now the newer
        put(&store, None, "c", spec(100, 0)).unwrap();
        assert!(store.info(None, "a").is_ok());
        assert_eq!(store.info(None, "b"), Err(StoreError::NotFound("b".into())));
        assert!(store.bytes() <= 2 * one + one / 2);
        // A map larger than the whole budget is refused.
        let tiny = MapStore::new(10);
        assert!(matches!(
            put(&tiny, None, "a", spec(10, 0)),
            Err(StoreError::TooLarge { .. })
        ));
    }
}
