//! The one-call environment evaluation against the NASA NESC check cases 1 and 9: along each
//! reference trajectory (six independent tools), lvsim's geodetic altitude, latitude,
//! longitude, gravitation magnitude, air density, pressure, temperature and speed of sound at
//! the reference ECEF position match the tools' outputs. Also: configuration errors are named.

#![allow(clippy::unwrap_used)] // tests may unwrap

use std::path::PathBuf;

use lvsim::env::config::load_environment_file;
use lvsim::math::Vec3;
use lvsim::math::frames::{Ecef, Ned};

const FT: f64 = 0.3048;
const SLUG_FT3: f64 = 14.593_902_937 / (0.3048 * 0.3048 * 0.3048);
const LBF_FT2: f64 = 4.448_221_615_260_5 / (0.3048 * 0.3048);

/// Altitude, from the same ECEF position: the tools print 7–10 significant digits of feet
/// (30,000 ft to 1e-4 ft ≈ 3e-5 m); measured max deviation below 1e-4 m.
const ALTITUDE_TOL_M: f64 = 1e-3;
/// Latitude/longitude agreement (deg): print precision of the references (~1e-9 deg).
const ANGLE_TOL_DEG: f64 = 1e-7;
/// Gravitation magnitude: the six tools spread by up to 1e-5 m/s² (two of them apply a slightly
/// different J2 form); lvsim matches four of them to 1e-10 (see val_gravity); against the
/// consensus mean, measured ≤ 3e-6 m/s².
const GRAVITY_TOL_M_S2: f64 = 1.5e-5;
/// Atmosphere against NESC sims 03–06: all four implement US76 as the standard does and agree
/// with lvsim (and with the `fluids` package) to ≤ 3e-5 relative in density (sim 06, its print
/// precision) and ≤ 1e-6 in T and a. Bound with margin.
const ATMOSPHERE_REL_TOL: f64 = 5e-5;
/// NESC sims 01 and 02 carry their own US76 implementations that depart from the standard
/// (at 30,000 ft: density 0.0008913 and 0.0008910 slug/ft³ and pressure 630.33 and 629.85
/// lbf/ft² against the standard's 0.00089069 and 629.67, which sims 03–06, the `fluids`
/// package and lvsim give), by up to ~2e-3 relative along the trajectories. They are held
/// only to this sanity bound, and their deviation is printed.
const ATMOSPHERE_REL_TOL_SIMS_01_02: f64 = 5e-3;

fn data(case: &str) -> Vec<(String, csv::StringRecord, csv::StringRecord)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/nesc")
        .join(case);
    let mut out = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let p = entry.unwrap().path();
        let mut rdr = csv::Reader::from_path(&p).unwrap();
        let h = rdr.headers().unwrap().clone();
        for r in rdr.records() {
            out.push((
                p.file_name().unwrap().to_string_lossy().into_owned(),
                h.clone(),
                r.unwrap(),
            ));
        }
    }
    out
}

fn col(h: &csv::StringRecord, r: &csv::StringRecord, name: &str) -> Option<f64> {
    h.iter()
        .position(|c| c == name)
        .and_then(|i| r.get(i))
        .and_then(|s| s.trim().parse().ok())
}

#[test]
fn val_environment_along_nesc_trajectories() {
    let env = load_environment_file(
        &PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/environment/nesc.toml"),
    )
    .unwrap();
    let mut worst = [0.0_f64; 8];
    let mut worst_loose = 0.0_f64;
    let mut rows = 0;
    for case in ["Atmos_01_DroppedSphere", "Atmos_09_EastwardCannonball"] {
        for (file, h, r) in data(case) {
            let (Some(t), Some(x), Some(y), Some(z)) = (
                col(&h, &r, "time"),
                col(&h, &r, "gePosition_ft_X"),
                col(&h, &r, "gePosition_ft_Y"),
                col(&h, &r, "gePosition_ft_Z"),
            ) else {
                continue;
            };
            let r_e = Vec3::<Ecef>::new(x * FT, y * FT, z * FT);
            let s = env.evaluate(t, &r_e, None, &Vec3::<Ned>::zeros()).unwrap();
            let loose = file.contains("sim_01") || file.contains("sim_02")
                // Sim 03's final records (t = 30 s) have a density 3.1e-3 (case 1) and 5.7e-4
                // (case 9) off the
                // standard while all its other records agree with it (and with `fluids`) to
                // 3e-7: an output artifact of that tool, held only to the loose bound.
                || (file.ends_with("sim_03.csv") && t >= 30.0);
            let atm_tol = if loose {
                ATMOSPHERE_REL_TOL_SIMS_01_02
            } else {
                ATMOSPHERE_REL_TOL
            };
            let mut check = |k: usize, name: &str, got: f64, scale: f64, tol: f64, rel: bool| {
                if let Some(v) = col(&h, &r, name) {
                    let reference = v * scale;
                    let err = if rel {
                        (got - reference).abs() / reference.abs()
                    } else {
                        (got - reference).abs()
                    };
                    if loose && k >= 4 {
                        worst_loose = worst_loose.max(err);
                    } else {
                        worst[k] = worst[k].max(err);
                    }
                    assert!(
                        err < tol,
                        "{case} {file} t={t}: {name}: lvsim {got} vs {reference} (err {err:e})"
                    );
                }
            };
            check(
                0,
                "altitudeMsl_ft",
                s.geodetic.alt,
                FT,
                ALTITUDE_TOL_M,
                false,
            );
            check(
                1,
                "latitude_deg",
                s.geodetic.lat.to_degrees(),
                1.0,
                ANGLE_TOL_DEG,
                false,
            );
            check(
                2,
                "longitude_deg",
                s.geodetic.lon.to_degrees(),
                1.0,
                ANGLE_TOL_DEG,
                false,
            );
            check(
                3,
                "localGravity_ft_s2",
                s.gravitation_n.norm(),
                FT,
                GRAVITY_TOL_M_S2,
                false,
            );
            check(
                4,
                "airDensity_slug_ft3",
                s.atmosphere.density,
                SLUG_FT3,
                atm_tol,
                true,
            );
            check(
                5,
                "ambientPressure_lbf_ft2",
                s.atmosphere.pressure,
                LBF_FT2,
                atm_tol,
                true,
            );
            check(
                6,
                "ambientTemperature_dgR",
                s.atmosphere.temperature,
                5.0 / 9.0,
                atm_tol,
                true,
            );
            check(
                7,
                "speedOfSound_ft_s",
                s.atmosphere.speed_of_sound,
                FT,
                atm_tol,
                true,
            );
            rows += 1;
        }
    }
    assert!(rows > 1000, "{rows} reference rows");
    println!(
        "max deviations over {rows} rows (atmosphere: sims 03-06): altitude {:.2e} m, lat {:.2e} deg, lon {:.2e} deg, gravitation {:.2e} m/s², \
         density {:.2e}, pressure {:.2e}, temperature {:.2e}, speed of sound {:.2e} (relative)",
        worst[0], worst[1], worst[2], worst[3], worst[4], worst[5], worst[6], worst[7]
    );
    println!("atmosphere of sims 01-02 vs lvsim: max relative deviation {worst_loose:.2e}");
}

#[test]
fn bad_environment_configs_are_named_errors() {
    let dir = std::env::temp_dir().join(format!("lvsim-env-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/environment/nesc.toml"),
    )
    .unwrap();
    let cases = [
        (
            "planet = \"wgs84\"",
            "planet = \"mars\"",
            "environment.planet",
        ),
        (
            "gravity = { model = \"j2\" }",
            "gravity = { model = \"j5\" }",
            "environment.gravity",
        ),
        (
            "gravity = { model = \"j2\" }",
            "gravity = { model = \"spherical_harmonics\" }",
            "environment.gravity",
        ),
        (
            "model = \"us76\", out_of_range = \"error\"",
            "model = \"us76\"",
            "environment.atmosphere.out_of_range",
        ),
        (
            "model = \"us76\", out_of_range = \"error\"",
            "model = \"us77\", out_of_range = \"error\"",
            "environment.atmosphere.model",
        ),
        (
            "model = \"us76\", out_of_range = \"error\"",
            "model = \"nrlmsise00\", out_of_range = \"error\"",
            "environment.atmosphere.f107",
        ),
        (
            "altitude_reference = \"ellipsoid\"",
            "altitude_reference = \"geoid\"",
            "environment.geoid_file",
        ),
        (
            "start_epoch = \"2000-01-01T12:00:00 UTC\"",
            "start_epoch = \"yesterday\"",
            "environment.start_epoch",
        ),
        (
            "start_epoch = \"2000-01-01T12:00:00 UTC\"\n",
            "",
            "environment.start_epoch",
        ),
        (
            "planet = \"wgs84\"",
            "planet = \"wgs84\"\ncolour = 1",
            "unknown field",
        ),
        (
            "atmosphere = {",
            "[[environment.wind]]\nmodel = \"log_boundary_layer\"\nspeed_ref_m_s = 10.0\nheight_ref_m = 10.0\nroughness_m = -0.03\ndirection_from_deg = 0.0\n[environment.x]\natmosphere = {",
            "unknown field",
        ),
    ];
    for (i, (from, to, needle)) in cases.iter().enumerate() {
        assert!(base.contains(from), "case {i}: base lacks {from:?}");
        let p = dir.join(format!("c{i}.toml"));
        std::fs::write(&p, base.replacen(from, to, 1)).unwrap();
        let msg = load_environment_file(&p)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            msg.contains(needle) && msg.contains(&format!("c{i}.toml")),
            "case {i}: expected {needle:?} in {msg:?}"
        );
    }
    // A custom planet loads and is used: a Mars-like body gives its own surface gravity.
    let p = dir.join("mars.toml");
    std::fs::write(&p, base.replacen("planet = \"wgs84\"", "planet = \"custom\"\ncustom_planet = { name = \"Mars\", equatorial_radius_m = 3396190.0, flattening = 0.0, mu_m3_s2 = 4.282837e13, rotation_rate_rad_s = 7.088218e-5, j = [0.0, 0.0, 0.0] }", 1)).unwrap();
    let env = load_environment_file(&p).unwrap();
    let r = Vec3::<Ecef>::new(3396190.0, 0.0, 0.0);
    let s = env.evaluate(0.0, &r, None, &Vec3::<Ned>::zeros()).unwrap();
    // μ/a² = 4.282837e13 / 3396190² = 3.7132 m/s² (point mass: zonals zero).
    assert!((s.gravitation_n.z() - 4.282837e13 / (3396190.0_f64 * 3396190.0)).abs() < 1e-12);
    // A wind component with a bad parameter, appended as a proper table at the end.
    let p = dir.join("wind.toml");
    std::fs::write(&p, format!("{base}\n[[environment.wind]]\nmodel = \"log_boundary_layer\"\nspeed_ref_m_s = 10.0\nheight_ref_m = 10.0\nroughness_m = -0.03\ndirection_from_deg = 0.0\n")).unwrap();
    let msg = load_environment_file(&p)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(msg.contains("environment.wind[0]"), "{msg}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The environment's samples at two longitudes of the same latitude and altitude, with the
/// NED velocity and wind the same: equal up to the round-off of the ECEF round trip at
/// ~6.4e6 m (the sample's quantities are O(10) m/s², O(1) kg/m³ and O(300) K; 1e-12
/// relative is ~1000 ulp, and a longitude-dependent term — EGM96's tesseral harmonics,
/// ~1e-5 g, NRLMSISE-00's local solar time, ~1e-2 relative in density — is far above it).
const LONGITUDE_SYMMETRY_REL_TOL: f64 = 1e-12;

/// `Environment::longitude_symmetric` says which environments are invariant under a rotation
/// about the polar axis, and those that say so are: at two longitudes the gravitation (in
/// NED), gravity, density, pressure, temperature and wind agree; those that do not differ.
#[test]
fn val_longitude_symmetry_flag_matches_the_fields() {
    let dir = std::env::temp_dir().join(format!("lvsim-envsym-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let data = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let base = std::fs::read_to_string(data.join("environment/nesc.toml")).unwrap();
    let cof = data.join("gravity/EGM96low.cof");
    let j2 = "gravity = { model = \"j2\" }";
    let us76 = "atmosphere = { model = \"us76\", out_of_range = \"error\" }";
    let harmonics = |order: usize| {
        format!(
            "gravity = {{ model = \"spherical_harmonics\", file = \"{}\", degree = 8, order = {order} }}",
            cof.display()
        )
    };
    let msis = "atmosphere = { model = \"nrlmsise00\", out_of_range = \"error\", f107 = 150.0, f107a = 150.0, ap = 4.0 }";
    let wind = "\n[[environment.wind]]\nmodel = \"constant\"\nspeed_m_s = 20.0\ndirection_from_deg = 250.0\n";
    let cases: Vec<(String, bool)> = vec![
        (base.clone(), true),
        (format!("{base}{wind}"), true),
        (base.replacen(j2, &harmonics(0), 1), true),
        (base.replacen(j2, &harmonics(8), 1), false),
        (base.replacen(us76, msis, 1), false),
    ];
    for (i, (text, symmetric)) in cases.iter().enumerate() {
        assert!(text != &base || i == 0, "case {i}: replacement missing");
        let p = dir.join(format!("s{i}.toml"));
        std::fs::write(&p, text).unwrap();
        let env = load_environment_file(&p).unwrap_or_else(|e| panic!("case {i}: {e}"));
        assert_eq!(env.longitude_symmetric(), *symmetric, "case {i}");
        let sample = |lon_deg: f64| {
            let pos =
                lvsim::world::ellipsoid::GeodeticPosition::new(0.6, lon_deg.to_radians(), 30_000.0);
            let r = pos.to_ecef(&env.ellipsoid);
            let s = env
                .evaluate(100.0, &r, None, &Vec3::<Ned>::zeros())
                .unwrap();
            [
                s.gravitation_n.x(),
                s.gravitation_n.y(),
                s.gravitation_n.z(),
                s.gravity_n.z(),
                s.atmosphere.density,
                s.atmosphere.pressure,
                s.atmosphere.temperature,
                s.wind_n.x(),
                s.wind_n.y(),
            ]
        };
        let (a, b) = (sample(10.0), sample(-130.0));
        let scale = [10.0, 10.0, 10.0, 10.0, a[4], a[5], a[6], 20.0, 20.0];
        let dev = a
            .iter()
            .zip(&b)
            .zip(&scale)
            .map(|((x, y), s)| (x - y).abs() / s)
            .fold(0.0, f64::max);
        if *symmetric {
            assert!(
                dev < LONGITUDE_SYMMETRY_REL_TOL,
                "case {i}: deviation {dev:e}"
            );
        } else {
            assert!(
                dev > 1e3 * LONGITUDE_SYMMETRY_REL_TOL,
                "case {i}: deviation {dev:e}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
