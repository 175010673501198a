//! The roads cache: generated broad-band and bound roads shared by the jobs of a run.

use super::kinds::RoadOf;
use crate::analysis;
use crate::analysis::bound::BoundRoad;
use crate::project::Settings;
use crate::road::BroadbandRoad;
use std::collections::{HashMap, HashSet};
use std::sync::{Arc, Mutex};

use crate::fsutil::fnv1a;

/// A generated road, or why it could not be generated.
pub(crate) type RoadCell = Arc<std::sync::OnceLock<Result<Arc<BroadbandRoad>, String>>>;

/// Roads shared by the jobs of a run (every variant drives the same road): the
/// random-road test's and one per ISO 8608 test, and the optimal bound's road as its
/// stepping loop reads it.
#[derive(Default)]
pub struct Roads {
    pub(crate) broadband: Mutex<HashMap<u64, RoadCell>>,
    pub(crate) bound: Mutex<HashMap<u64, BoundRoadCell>>,
}

/// A bound's road, or why it could not be made.
pub(crate) type BoundRoadCell = Arc<std::sync::OnceLock<Result<Arc<BoundRoad>, String>>>;

pub(crate) fn road_key(settings: &Settings, of: RoadOf) -> u64 {
    let text = match of {
        RoadOf::Noise => match &settings.noise.iso_road {
            None => serde_json::to_string(&(settings.dt_s, &settings.noise)),
            Some(road) => serde_json::to_string(&(settings.dt_s, settings.noise.duration_s, road)),
        },
        RoadOf::Iso(i) => serde_json::to_string(&(
            settings.dt_s,
            settings
                .iso_tests
                .get(i)
                .map(|t| test_identity(t, settings)),
        )),
        RoadOf::Bump => serde_json::to_string(&("bump", settings.dt_s, &settings.bump)),
    };
    fnv1a(text.unwrap_or_default().as_bytes())
}

/// What an ISO test's road is made of: its generated road and duration, or its measured
/// profile with the file's content hash (an edited file is another road), the speed and
/// the duration.
pub(crate) fn test_identity(t: &crate::project::IsoTest, settings: &Settings) -> String {
    let text = match &t.profile {
        None => serde_json::to_string(&(&t.road, t.duration_s)),
        Some(p) => {
            let hash = crate::profile::content_hash(p, &settings.base_dir)
                .map_or_else(|e| format!("unreadable: {e}"), |h| format!("{h:016x}"));
            // Not the file's name: moved or renamed, the same content is the same road.
            let spec = crate::project::RoadProfile {
                file: String::new(),
                ..p.clone()
            };
            serde_json::to_string(&(spec, hash, t.road.speed_m_s, t.duration_s))
        }
    };
    text.unwrap_or_default()
}

/// The cell of `key` in `map`, made on first use. The lock is held only to find the cell;
/// its value is made outside it, once, by the first job that needs it (jobs of other
/// settings do not wait). A poisoned lock only means another job panicked; the map is
/// still a valid cache.
pub(crate) fn cell_of<T: Default + Clone>(map: &Mutex<HashMap<u64, T>>, key: u64) -> T {
    map.lock()
        .unwrap_or_else(|e| e.into_inner())
        .entry(key)
        .or_default()
        .clone()
}

impl Roads {
    pub(crate) fn get(
        &self,
        settings: &Settings,
        of: RoadOf,
    ) -> Result<Arc<BroadbandRoad>, String> {
        cell_of(&self.broadband, road_key(settings, of))
            .get_or_init(|| {
                let road = match of {
                    RoadOf::Noise => analysis::noise_road(settings),
                    RoadOf::Iso(i) => match settings.iso_tests.get(i) {
                        Some(t) => analysis::test_road(t, &settings.base_dir, settings.dt_s),
                        None => Err(format!("ISO test {i} is not in the project")),
                    },
                    RoadOf::Bump => Err("the bump is not a broad-band road".into()),
                };
                road.map(Arc::new)
            })
            .clone()
    }

    /// The road of `of` as the optimal bound's stepping loop reads it.
    pub(crate) fn bound_road(
        &self,
        settings: &Settings,
        of: RoadOf,
    ) -> Result<Arc<BoundRoad>, String> {
        cell_of(&self.bound, road_key(settings, of))
            .get_or_init(|| match of {
                RoadOf::Bump => Ok(Arc::new(BoundRoad::bump(&settings.bump, settings.dt_s))),
                _ => self
                    .get(settings, of)
                    .map(|r| Arc::new(BoundRoad::broadband(&r))),
            })
            .clone()
    }

    /// Keep only the roads of `settings`.
    pub fn keep_only(&self, settings: &Settings) {
        let keys: HashSet<u64> = [RoadOf::Noise, RoadOf::Bump]
            .into_iter()
            .chain((0..settings.iso_tests.len()).map(RoadOf::Iso))
            .map(|of| road_key(settings, of))
            .collect();
        self.broadband
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .retain(|k, _| keys.contains(k));
        self.bound
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .retain(|k, _| keys.contains(k));
    }
}
