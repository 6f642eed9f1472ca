//! railfe: an explicit finite element program for railway rail joints.
//!
//! Data flow (see DESIGN.md and the README's Layout):
//! `deck::read` turns an ABAQUS-style deck into a [`model::Model`] (plain data);
//! [`engine::prepare`] turns the model into an immutable [`engine::Engine`] (one
//! [`engine::block::ElementBlock`] per element family, lumped mass, rigid bodies, ties,
//! contact configuration) and the [`state::State`] a run starts from; [`run`] runs the
//! steps in order ([`steps::explicit`], [`steps::frequency`], with
//! [`steps::mass_scaling`]) after the checks of [`preflight`], each of which reads the
//! engine and changes only the state, and hands the state at output times to the
//! observers of [`output`] (VTK frames, .pvd, history CSV, energy, summary JSON). [`post`]
//! reads results; [`studies`] are validation studies built on deck, mesh, run and post.
//! Everything that evolves is in `State`, which serializes: a run can stop after any
//! increment and continue to the same bits ([`run::resume`]). Contact is split by stage
//! in [`contact`] (pair configuration, search, geometry, laws, one kernel per kind,
//! coupling); where the layout differs from DESIGN.md (no `Comm` before MPI, no `*Static`
//! step, no body-frame search) the README's Layout section says why.
//!
//! ```
//! // A 2 kg mass on a 800 N/m spring, set moving at 1 m/s: period 2 pi sqrt(m/k) = 0.314 s.
//! let deck = "*Heading\nspring-mass\n*Node\n1, 0, 0, 0\n2, 1, 0, 0\n\
//!     *Element, type=SPRINGA, elset=S\n1, 1, 2\n*Element, type=MASS, elset=M\n2, 2\n\
//!     *Spring, elset=S\n800.\n*Mass, elset=M\n2.\n*Boundary\n1, ENCASTRE\n2, 2, 3\n\
//!     *Initial Conditions, type=VELOCITY\n2, 1, 1.0\n*Step\n*Dynamic, Explicit, direct user control\n1e-4, 0.0785\n\
//!     *Output, history, frequency=1\n*Node Output\nU1\n*End Step\n";
//! let model = railfe::deck::reader::read_str(deck, "spring.inp")?;
//! let dir = std::env::temp_dir().join("railfe-doc-spring");
//! let mut opts = railfe::run::RunOptions::new(dir, "spring");
//! opts.quiet = true;
//! let out = railfe::run::run(model, &opts)?;
//! // A quarter period later the mass is at its largest excursion v0 sqrt(m/k) = 0.05 m.
//! let u = out.summary.history.iter().find(|c| c.name == "U1:N2").unwrap();
//! assert!((u.max - 0.05).abs() < 0.05 * 0.01);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

// Numeric kernels index several fixed-size arrays in lockstep; `for k in 0..3` reads better
// there than zipped iterators.
#![allow(clippy::needless_range_loop)]

pub mod contact;
pub mod deck;
pub mod element;
pub mod energy;
pub mod engine;
pub mod error;
pub mod geom;
pub mod material;
pub mod mesh;
pub mod model;
pub mod output;
pub mod partition;
pub mod post;
pub mod preflight;
pub mod restart;
pub mod run;
pub mod state;
pub mod steps;
pub mod studies;

pub use error::{DeckError, Error, RunError};
