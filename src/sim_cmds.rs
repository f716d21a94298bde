//! `graspflow sim`: look at the simulated world without running a graph.

use anyhow::{bail, Result};
use graspflow_robot::Pepper;
use graspflow_sim::camera::Intrinsics;
use graspflow_sim::demonstrator::{views_per_position, Demonstrator, DemonstratorConfig};
use graspflow_sim::render::{Frame, Lighting, Renderer};
use graspflow_sim::scene::{marked_positions, Placement};
use std::path::{Path, PathBuf};

/// Look at the simulated Pepper without running a graph.
#[derive(clap::Subcommand, Debug)]
pub enum SimCommand {
    /// Render one bottom-camera frame of the simulated scene to a PNG.
    Snapshot {
        #[command(flatten)]
        cube: CubeArgs,
        /// Head yaw and pitch, radians.
        #[arg(long, value_name = "YAW,PITCH", default_value = "0,0.2", value_parser = parse_pair)]
        head: (f64, f64),
        /// Sensor noise, standard deviation in 8-bit steps.
        #[arg(long, default_value_t = 0.0)]
        noise: f64,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        #[arg(short, long, default_value = "frame.png")]
        output: PathBuf,
    },
    /// The scripted demonstrator's grasps at the 24 marked positions.
    Demonstrations {
        /// Images over all positions (the paper's 574).
        #[arg(long, default_value_t = 574)]
        images: usize,
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
}

impl SimCommand {
    pub fn run(self) -> Result<()> {
        match self {
            Self::Snapshot { cube, head, noise, seed, output } => snapshot(&cube, head, noise, seed, &output),
            Self::Demonstrations { images, seed } => demonstrations(images, seed),
        }
    }
}

/// Where the cube is for a snapshot.
#[derive(clap::Args, Debug)]
#[group(multiple = false)]
pub struct CubeArgs {
    /// Cube position on the table, torso frame, metres: `x,y`.
    #[arg(long, value_name = "X,Y", value_parser = parse_pair)]
    position: Option<(f64, f64)>,
    /// One of the 24 marked positions, 0..23 (row-major, nearest row first, right to left).
    #[arg(long, value_name = "INDEX")]
    marked: Option<usize>,
    /// No cube on the table.
    #[arg(long)]
    empty: bool,
}

fn parse_pair(text: &str) -> Result<(f64, f64), String> {
    let parse = |s: &str| s.trim().parse::<f64>().map_err(|err| format!("{s:?}: {err}"));
    match text.split_once(',') {
        Some((a, b)) => Ok((parse(a)?, parse(b)?)),
        None => Err(format!("{text:?}: expected two numbers separated by a comma")),
    }
}

fn load() -> Result<(Pepper, Renderer)> {
    let pepper = Pepper::load_default()?;
    let renderer = Renderer::new(pepper.clone(), Intrinsics::default());
    Ok((pepper, renderer))
}

fn placement(cube: &CubeArgs) -> Result<Option<Placement>> {
    let marked = marked_positions();
    Ok(match (cube.position, cube.marked, cube.empty) {
        (Some((x_m, y_m)), _, _) => Some(Placement::at(x_m, y_m)),
        (_, Some(index), _) => match marked.get(index) {
            Some(placement) => Some(*placement),
            None => bail!(
                "--marked {index}: there are {} marked positions, 0..{}",
                marked.len(),
                marked.len() - 1
            ),
        },
        (_, _, true) => None,
        _ => Some(marked[0]),
    })
}

/// Renders one frame and writes it as a PNG.
fn snapshot(cube: &CubeArgs, head: (f64, f64), noise_std: f64, seed: u64, out: &Path) -> Result<()> {
    let (_, renderer) = load()?;
    let placement = placement(cube)?;
    let frame = renderer.render(head.0, head.1, placement, &Lighting { gain: 1.0, noise_std }, seed);
    write_png(&frame, out)?;
    match frame.mark_centre_px {
        Some(p) => println!(
            "{}: mark centre at ({:.2}, {:.2}) px, {:.1} px area",
            out.display(),
            p.x,
            p.y,
            frame.mark_area_px
        ),
        None => println!("{}: no mark in view", out.display()),
    }
    Ok(())
}

fn write_png(frame: &Frame, out: &Path) -> Result<()> {
    Ok(graspflow_figures::png::write_rgb(out, frame.width, frame.height, &frame.rgb)?)
}

/// The scripted demonstrator's plan for the 24 marked positions, one line each.
fn demonstrations(images: usize, seed: u64) -> Result<()> {
    let (pepper, renderer) = load()?;
    let config = DemonstratorConfig::default();
    let mut demonstrator = Demonstrator::new(&pepper, &renderer, config, seed);
    let positions = marked_positions();
    println!("{:>3} {:>7} {:>7} {:>5} {:>6} {:>9}", "#", "x m", "y m", "arm", "views", "hand mm");
    let mut total = 0;
    for (index, (placement, views)) in
        positions.iter().zip(views_per_position(images, positions.len())).enumerate()
    {
        let demo = demonstrator.demonstrate(*placement, views)?;
        let angles: [f64; 5] = std::array::from_fn(|i| demo.final_angles[i]);
        let hand = pepper.torso_from_hand(demo.arm, &angles, config.tool);
        let error_mm = (hand - placement.cube_centre()).norm() * 1000.0;
        println!(
            "{index:>3} {:>7.3} {:>7.3} {:>5} {views:>6} {error_mm:>9.2}",
            placement.x_m,
            placement.y_m,
            format!("{:?}", demo.arm)
        );
        total += views;
    }
    println!("{total} images over {} positions, hand errors at the {} point", positions.len(), config.tool);
    Ok(())
}
