//! What the station needs to know to estimate: its radars and position references, the estimator's and the
//! association's settings. The engine owns these types (as ntp-proto owns its algorithm's configuration);
//! the daemon's `config` module reads the TOML file into them and checks them, and adds only what is the daemon's own
//! (feeds, report, checkpoint, metrics). The serde derives say how each table is written in that file.

use serde::{Deserialize, Serialize};

use azbias_core::radar::{Term, TermSet, DEFAULT_AZIMUTH_SIGMA_DEG, DEFAULT_RANGE_SIGMA_M};

use crate::associate::AssociationConfig;

/// A station's configuration: what [`super::Station::new`] builds a station from.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StationConfig {
    pub radars: Vec<RadarConfig>,
    /// Position references (ADS-B), in file order: in the problem they follow the radars.
    pub references: Vec<ReferenceConfig>,
    pub estimator: EstimatorConfig,
    pub association: AssociationConfig,
}

impl StationConfig {
    /// The radar with this SAC/SIC and its index in [`StationConfig::radars`].
    pub fn radar_index(&self, sac: u8, sic: u8) -> Option<usize> {
        self.radars
            .iter()
            .position(|radar| radar.sac == sac && radar.sic == sic)
    }

    /// The reference with this SAC/SIC and its index in [`StationConfig::references`].
    pub fn reference_index(&self, sac: u8, sic: u8) -> Option<usize> {
        self.references
            .iter()
            .position(|reference| reference.sac == sac && reference.sic == sic)
    }

    /// The index in the problem's sensor list (radars, then references) of the radar or reference with this
    /// SAC/SIC.
    pub fn sensor_index(&self, sac: u8, sic: u8) -> Option<usize> {
        self.radar_index(sac, sic)
            .or_else(|| self.reference_index(sac, sic).map(|index| self.radars.len() + index))
    }
}

/// Plots kept per solve when the file does not say (s).
pub const DEFAULT_WINDOW_S: f64 = 1800.0;
/// Time between solves when the file does not say (s of plot time).
pub const DEFAULT_PERIOD_S: f64 = 60.0;
/// Cap on the plots the station holds when the file does not say: one hour of 8 radars seeing 60 aircraft is
/// about 400 000.
pub const DEFAULT_MAX_PLOTS: usize = 1_000_000;
/// Random-walk drift assumed for a radar's bias when the file does not say (deg per square-root hour).
pub const DEFAULT_BIAS_DRIFT_DEG_PER_SQRT_H: f64 = 0.01;

/// One `[[radar]]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RadarConfig {
    pub name: String,
    pub sac: u8,
    pub sic: u8,
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    /// Antenna height above the WGS-84 ellipsoid (m).
    pub height_m: f64,
    #[serde(default = "default_range_sigma_m")]
    pub range_sigma_m: f64,
    #[serde(default = "default_azimuth_sigma_deg")]
    pub azimuth_sigma_deg: f64,
    /// The error terms to estimate for this radar; `None`: those of `[estimator] terms`. `[]`: a reference radar.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terms: Option<Vec<TermName>>,
}

impl RadarConfig {
    /// The radar as the core's estimator knows it, estimating its own `terms` or else `default_terms`.
    pub fn to_radar(&self, default_terms: &[TermName]) -> azbias_core::radar::Radar {
        azbias_core::radar::Radar {
            site: azbias_core::geo::Geodetic::from_degrees(self.latitude_deg, self.longitude_deg, self.height_m),
            range_sigma_m: self.range_sigma_m,
            azimuth_sigma_rad: self.azimuth_sigma_deg.to_radians(),
            terms: TermName::set(self.terms.as_deref().unwrap_or(default_terms)),
            kind: azbias_core::radar::SensorKind::Radar,
        }
    }
}

/// 1-sigma per horizontal axis of an ADS-B position when the file does not say (m): NACp 9 bounds the 95 %
/// horizontal error by 30 m, that is about 12 m per axis; GNSS receivers of the fleet do better than their bound.
pub const DEFAULT_REFERENCE_HORIZONTAL_SIGMA_M: f64 = 10.0;
/// 1-sigma of an ADS-B geometric height when the file does not say (m): GNSS heights are about 1.5 times worse
/// than horizontal positions, and I021/140 is quantised to 6.25 ft (1.9 m).
pub const DEFAULT_REFERENCE_VERTICAL_SIGMA_M: f64 = 15.0;
/// Lowest NIC (I021/090) of a report used when the file does not say: 7, a containment radius below 0.2 NM, the
/// floor 14 CFR 91.227 sets for ADS-B Out. Below it the position source itself doubts the fix.
pub const DEFAULT_MIN_NIC: u8 = 7;
/// Lowest NACp (I021/090) of a report used when the file does not say: 9, a 95 % accuracy bound of 30 m, the
/// accuracy [`DEFAULT_REFERENCE_HORIZONTAL_SIGMA_M`] assumes. Lower it only with a larger `horizontal_sigma_m`
/// (NACp 8: 93 m, about 40 m per axis).
pub const DEFAULT_MIN_NACP: u8 = 9;
/// Largest NIC and NACp (DO-260B): both are 4-bit categories 0 to 11.
pub const MAX_QUALITY_CATEGORY: u8 = 11;

/// What kind of position reference a `[[reference]]` is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ReferenceKind {
    /// ADS-B reports (CAT021) from a ground station or a network's ADS-B server: GNSS positions broadcast by the
    /// aircraft, matched to radar plots through the 24-bit address.
    Adsb,
}

/// One `[[reference]]`: a source of unbiased 3-D aircraft positions. With one, a single radar's terms become
/// observable and the time-stamp biases absolute (gauge `reference`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceConfig {
    pub name: String,
    pub kind: ReferenceKind,
    /// The data source of its reports (I021/010).
    pub sac: u8,
    pub sic: u8,
    /// 1-sigma per horizontal axis (east, north) of its positions (m).
    #[serde(default = "default_reference_horizontal_sigma_m")]
    pub horizontal_sigma_m: f64,
    /// 1-sigma of its geometric heights (I021/140, above the WGS-84 ellipsoid) (m).
    #[serde(default = "default_reference_vertical_sigma_m")]
    pub vertical_sigma_m: f64,
    /// Reports whose NIC is below this are dropped (and counted). From MOPS version 0 transponders the field is
    /// NUCp (NUCp 7: protection limit below 0.1 NM), taken against the same floor; they send no NACp, so the
    /// default `min_nacp` drops them anyway.
    #[serde(default = "default_min_nic")]
    pub min_nic: u8,
    /// Reports whose NACp is below this, or that carry none, are dropped (and counted); 0 takes reports without
    /// NACp too.
    #[serde(default = "default_min_nacp")]
    pub min_nacp: u8,
}

/// An error term as the configuration names it. `eccentricity` is the once-per-revolution azimuth error, two
/// unknowns (its sine and cosine parts).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TermName {
    AzimuthBias,
    Eccentricity,
    RangeBias,
    RangeGain,
    TimeBias,
}

impl TermName {
    /// The whole error model, the default.
    pub const ALL: [TermName; 5] = [
        TermName::AzimuthBias,
        TermName::Eccentricity,
        TermName::RangeBias,
        TermName::RangeGain,
        TermName::TimeBias,
    ];

    /// The core's terms for these names.
    pub fn set(names: &[TermName]) -> TermSet {
        let mut set = TermSet::NONE;
        for name in names {
            match name {
                TermName::AzimuthBias => set.insert(Term::AzimuthBias),
                TermName::Eccentricity => {
                    set.insert(Term::EccentricitySin);
                    set.insert(Term::EccentricityCos);
                }
                TermName::RangeBias => set.insert(Term::RangeBias),
                TermName::RangeGain => set.insert(Term::RangeGain),
                TermName::TimeBias => set.insert(Term::TimeBias),
            }
        }
        set
    }
}

/// Which core solver a station uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum SolverKind {
    /// Structured Levenberg–Marquardt.
    #[default]
    Lm,
    /// Hooke–Jeeves pattern search with Monte-Carlo perturbations (the source's method; slower).
    HookeJeeves,
}

impl SolverKind {
    /// The name reports carry (`"lm"`, `"hooke-jeeves"`).
    pub fn name(&self) -> &'static str {
        match self {
            SolverKind::Lm => "lm",
            SolverKind::HookeJeeves => "hooke-jeeves",
        }
    }
}

/// `[estimator]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EstimatorConfig {
    /// Plots kept per solve (s of plot time).
    pub window_s: f64,
    /// How often to solve (s of plot time; also of wall time when the feeds go quiet).
    pub period_s: f64,
    /// Spacing of track vertices (s); see `azbias_core::problem::DEFAULT_VERTEX_SPACING_S`.
    pub vertex_spacing_s: f64,
    pub solver: SolverKind,
    /// Most plots held at once; past it the oldest are dropped and counted.
    pub max_plots: usize,
    /// How fast a radar's bias may drift: the random walk of the filter that combines successive solves
    /// (deg per square-root hour).
    pub bias_drift_deg_per_sqrt_h: f64,
    /// The error terms estimated for every radar that does not name its own.
    pub terms: Vec<TermName>,
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        EstimatorConfig {
            window_s: DEFAULT_WINDOW_S,
            period_s: DEFAULT_PERIOD_S,
            vertex_spacing_s: azbias_core::problem::DEFAULT_VERTEX_SPACING_S,
            solver: SolverKind::Lm,
            max_plots: DEFAULT_MAX_PLOTS,
            bias_drift_deg_per_sqrt_h: DEFAULT_BIAS_DRIFT_DEG_PER_SQRT_H,
            terms: TermName::ALL.to_vec(),
        }
    }
}

fn default_range_sigma_m() -> f64 {
    DEFAULT_RANGE_SIGMA_M
}

fn default_azimuth_sigma_deg() -> f64 {
    DEFAULT_AZIMUTH_SIGMA_DEG
}

fn default_reference_horizontal_sigma_m() -> f64 {
    DEFAULT_REFERENCE_HORIZONTAL_SIGMA_M
}

fn default_reference_vertical_sigma_m() -> f64 {
    DEFAULT_REFERENCE_VERTICAL_SIGMA_M
}

fn default_min_nic() -> u8 {
    DEFAULT_MIN_NIC
}

fn default_min_nacp() -> u8 {
    DEFAULT_MIN_NACP
}
