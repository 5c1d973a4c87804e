//! `packice hull`, `packice hydrostatics` and `packice open-water`: the ship alone.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use serde::Serialize;

use packice::hull::{ShipHull, stl};
use packice::hydrostatics::{self, Hydrostatics, Particulars};
use packice::open_water;
use packice::output::hull_view;
use packice::run::world;
use packice::scene::{self, LoadedScene};

/// Arguments of `packice hull`.
#[derive(clap::Args)]
pub struct HullArgs {
    /// Built-in scene name or path to a scene file.
    scene: String,
    /// STL file to write.
    #[arg(long, default_value = "hull.stl")]
    out: PathBuf,
    /// Write ASCII STL instead of binary.
    #[arg(long)]
    ascii: bool,
    /// Also draw the hull to this PNG file.
    #[arg(long)]
    png: Option<PathBuf>,
}

/// Arguments of `packice hydrostatics`.
#[derive(clap::Args)]
pub struct HydrostaticsArgs {
    /// Built-in scene name or path to a scene file.
    scene: String,
    /// Draft at Lpp/2, m [default: the design draft].
    #[arg(long)]
    draft: Option<f64>,
    /// Trim angle, rad, positive bow down.
    #[arg(long, default_value_t = 0.0)]
    trim: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// Arguments of `packice open-water`.
#[derive(clap::Args)]
pub struct OpenWaterArgs {
    /// Built-in scene name or path to a scene file.
    scene: String,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

fn load_hull(name: &str) -> Result<(LoadedScene, ShipHull, f64)> {
    let loaded = scene::load(name)?;
    let Some(hull) = world::ship_hull(&loaded)? else {
        bail!(
            "{} has no [ship]: there is no hull to work on",
            loaded.origin
        );
    };
    let ship = loaded.scene.ship.as_ref().expect("a hull implies a ship");
    let kg = ship
        .kg_m
        .map(|k| k.get())
        .unwrap_or(scene::DEFAULT_KG_FRACTION_OF_DEPTH * hull.depth_m);
    Ok((loaded, hull, kg))
}

pub fn run_hull(args: HullArgs) -> Result<()> {
    let (loaded, hull, _) = load_hull(&args.scene)?;
    hull.mesh.check(&hull.origin)?;
    let format = if args.ascii {
        stl::StlFormat::Ascii
    } else {
        stl::StlFormat::Binary
    };
    stl::write(&hull.mesh, &args.out, format)?;
    let h = open_water::design_hydrostatics(&hull, &loaded.scene.water, 0.0);
    let (lo, hi) = hull.mesh.bounds();
    println!(
        "{}: {} vertices, {} triangles, watertight and outward-oriented",
        hull.origin,
        hull.mesh.vertices.len(),
        hull.mesh.triangles.len()
    );
    println!(
        "extent x {:.4}..{:.4} m, y {:.4}..{:.4} m, z {:.4}..{:.4} m; enclosed volume {:.6} m^3",
        lo.x,
        hi.x,
        lo.y,
        hi.y,
        lo.z,
        hi.z,
        hull.mesh.signed_volume()
    );
    println!(
        "at T = {} m: Cb = {:.5}, Cm = {:.5}, Cwp = {:.5}",
        hull.draft_m, h.cb, h.cm, h.cwp
    );
    println!("wrote {}", args.out.display());
    if let Some(png) = args.png {
        hull_view::write(&hull.mesh, hull.draft_m, &png)?;
        println!("wrote {}", png.display());
    }
    Ok(())
}

#[derive(Serialize)]
struct HydrostaticsJson<'a> {
    scene: &'a str,
    hull: &'a str,
    water_density_kg_m3: f64,
    at_draft: &'a Hydrostatics,
    design_mass_kg: f64,
    equilibrium_for_design_mass: &'a Hydrostatics,
}

pub fn run_hydrostatics(args: HydrostaticsArgs) -> Result<()> {
    let (loaded, hull, kg) = load_hull(&args.scene)?;
    let water = &loaded.scene.water;
    let rho = water.density_kg_m3.get();
    let draft = args.draft.unwrap_or(hull.draft_m);
    if !(draft > 0.0 && draft < hull.depth_m) {
        bail!(
            "--draft {draft}: expected a draft between 0 and the depth {} m",
            hull.depth_m
        );
    }
    let particulars = Particulars {
        lpp_m: hull.lpp_m,
        beam_m: hull.beam_m,
    };
    let h = hydrostatics::hydrostatics(&hull.mesh, particulars, draft, args.trim, rho, kg);
    let design = open_water::design_hydrostatics(&hull, water, kg);
    let eq = hydrostatics::floating_equilibrium(
        &hull.mesh,
        particulars,
        design.displacement_kg,
        design.lcb_m,
        kg,
        rho,
    )
    .context("floating equilibrium of the design mass")?;
    if args.json {
        let json = HydrostaticsJson {
            scene: &loaded.scene.name,
            hull: &hull.origin,
            water_density_kg_m3: rho,
            at_draft: &h,
            design_mass_kg: design.displacement_kg,
            equilibrium_for_design_mass: &eq,
        };
        println!("{}", serde_json::to_string_pretty(&json)?);
        return Ok(());
    }
    println!(
        "{} ({}), water {} kg/m^3; body frame: x from the AP, z from the keel",
        loaded.scene.name, hull.origin, rho
    );
    print_table(&h);
    println!(
        "floating equilibrium of the design mass {:.3} kg with LCG = LCB = {:.4} m: draft {:.6} m, \
         trim {:.3e} rad",
        design.displacement_kg, design.lcb_m, eq.draft_m, eq.trim_rad
    );
    Ok(())
}

fn print_table(h: &Hydrostatics) {
    let rows: [(&str, f64, &str); 20] = [
        ("draft at Lpp/2", h.draft_m, "m"),
        ("trim (bow down)", h.trim_rad, "rad"),
        ("displaced volume", h.volume_m3, "m^3"),
        ("displacement", h.displacement_kg, "kg"),
        ("wetted surface", h.wetted_area_m2, "m^2"),
        ("waterplane area", h.waterplane_area_m2, "m^2"),
        ("waterline length", h.waterline_length_m, "m"),
        ("waterline breadth", h.waterline_breadth_m, "m"),
        ("Cb", h.cb, ""),
        ("Cm", h.cm, ""),
        ("Cwp", h.cwp, ""),
        ("Cp", h.cp, ""),
        ("LCB (from AP)", h.lcb_m, "m"),
        ("LCF (from AP)", h.lcf_m, "m"),
        ("KB", h.kb_m, "m"),
        ("KG (assumed)", h.kg_m, "m"),
        ("BM_T", h.bm_t_m, "m"),
        ("BM_L", h.bm_l_m, "m"),
        ("GM_T", h.gm_t_m, "m"),
        ("GM_L", h.gm_l_m, "m"),
    ];
    for (name, value, unit) in rows {
        println!("  {name:<18} {value:>14.6} {unit}");
    }
}

pub fn run_open_water(args: OpenWaterArgs) -> Result<()> {
    let (loaded, hull, kg) = load_hull(&args.scene)?;
    let water = &loaded.scene.water;
    let ship = loaded.scene.ship.as_ref().expect("a hull implies a ship");
    let speeds: Vec<f64> = ship.speeds_mps.iter().map(|s| s.get()).collect();
    let h = open_water::design_hydrostatics(&hull, water, kg);
    let curve = open_water::resistance_curve(&hull, &h, water, &speeds);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&curve)?);
        return Ok(());
    }
    println!(
        "{} ({}), model scale, water {} kg/m^3, nu {:e} m^2/s at {} deg C; S = {:.4} m^2 (mesh)",
        loaded.scene.name,
        hull.origin,
        water.density_kg_m3,
        water.kinematic_viscosity_m2_s.get(),
        water.temperature_c,
        h.wetted_area_m2
    );
    println!(
        "  U (m/s)  Fn(Lpp)   Re        C_F       ITTC-57 R_F (N)  (1+k1) R_F (N)  HM R_W (N)  HM total (N)"
    );
    for p in &curve {
        let r = &p.holtrop_mennen;
        println!(
            "  {:<7.3}  {:<7.4}  {:<8.3e}  {:<8.6}  {:>15.4}  {:>14.4}  {:>10.4}  {:>12.4}",
            p.speed_mps,
            p.froude_lpp,
            r.reynolds,
            r.cf,
            p.ittc57_friction_n,
            p.ittc57_viscous_n,
            r.wave_n,
            p.holtrop_mennen_n
        );
    }
    if let Some(p) = curve.first() {
        println!(
            "  form factor 1 + k1 = {:.4} (Holtrop-Mennen 1982)",
            p.holtrop_mennen.form_factor
        );
    }
    let mut outside: Vec<String> = Vec::new();
    for p in &curve {
        for c in p.validity.iter().filter(|c| !c.inside) {
            let s = format!("{} = {:.4} (range {}..{})", c.name, c.value, c.min, c.max);
            if !outside.contains(&s) {
                outside.push(s);
            }
        }
    }
    if outside.is_empty() {
        println!(
            "  Holtrop-Mennen validity (tankers and bulk carriers, Holtrop 1984): inside the range"
        );
    } else {
        println!(
            "  Holtrop-Mennen validity (tankers and bulk carriers, Holtrop 1984): outside for {}",
            outside.join(", ")
        );
    }
    Ok(())
}
