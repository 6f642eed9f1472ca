//! The reader's own list of keywords, as data: every keyword railfe reads and honours,
//! accepts with a warning (a request it cannot honour, skipped as ABAQUS skips what it
//! cannot write), or refuses with the reason, with the parameters it takes and where in the
//! deck it may stand.
//!
//! Written names are resolved against this list the way the ABAQUS input syntax rules say
//! (Abaqus Analysis User's Guide, "Input syntax rules"): case and blanks are ignored
//! (`*ENDSTEP` is `*End Step`, `timeinterval=` is `time interval=`), and a keyword or
//! parameter need not be spelled out when the characters given distinguish it from every
//! other one (`time int=`, `*Dens`). An abbreviation that fits several is refused with the
//! candidates. The README's keyword table is [`markdown_table`] of this list.

use super::block::Block;
use super::lexer::normalize;
use crate::error::DeckError;

/// What railfe does with a keyword.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Support {
    /// Read into the model and acted on (some parameter values may still be refused or
    /// warned: the note says which).
    Honoured,
    /// Accepted with one warning naming the line; its data are skipped.
    Warned,
    /// Refused with the reason in the note.
    Rejected,
}

/// Where a keyword may stand.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    /// Model data: outside any `*Step`.
    Model,
    /// History data: inside a `*Step`.
    Step,
    /// Either.
    Any,
}

#[derive(Debug)]
pub struct KeywordSpec {
    /// As written in the manuals, with its star: `*Solid Section`.
    pub name: &'static str,
    pub level: Level,
    pub support: Support,
    /// Parameters the reader takes (upper case, single-spaced); `None`: not checked (the
    /// keyword is skipped or refused whatever its parameters).
    pub params: Option<&'static [&'static str]>,
    /// What railfe does with it, for the README table and for the warning or refusal.
    pub note: &'static str,
}

impl KeywordSpec {
    /// The upper-case, single-spaced key the reader matches on: `SOLID SECTION`.
    pub fn key(&self) -> String {
        normalize(self.name.trim_start_matches('*'))
    }
}

const fn read(
    name: &'static str,
    level: Level,
    params: &'static [&'static str],
    note: &'static str,
) -> KeywordSpec {
    KeywordSpec {
        name,
        level,
        support: Support::Honoured,
        params: Some(params),
        note,
    }
}

const fn warned(name: &'static str, note: &'static str) -> KeywordSpec {
    KeywordSpec {
        name,
        level: Level::Any,
        support: Support::Warned,
        params: None,
        note,
    }
}

const fn rejected(name: &'static str, note: &'static str) -> KeywordSpec {
    KeywordSpec {
        name,
        level: Level::Any,
        support: Support::Rejected,
        params: None,
        note,
    }
}

use Level::{Any, Model, Step};

const LEGACY_OUTPUT: &str =
    "a .fil/.dat request, skipped: railfe writes VTK frames and CSV histories (use *Output with *Node Output and *Element Output)";

/// Every keyword the reader knows.
pub const KEYWORDS: &[KeywordSpec] = &[
    // ----- model data -----
    read("*Heading", Model, &[], "title text, kept in the model"),
    read(
        "*Preprint",
        Any,
        &["ECHO", "MODEL", "HISTORY", "CONTACT", "PARSUBSTITUTION", "PARVALUES", "MASSPROP"],
        "printout controls: no effect (railfe writes no .dat file)",
    ),
    read(
        "*Parameter",
        Any,
        &[],
        "name = expression lines (numbers, + - * / **, parentheses, pi, e, math functions such as sqrt, sin, min; Python 3 rules); <name> in later keyword and data lines is replaced by the value",
    ),
    read("*Include", Any, &["INPUT"], "file relative to the including file"),
    read("*Part", Model, &["NAME"], "replayed for every *Instance of it"),
    read("*End Part", Model, &[], ""),
    read("*Assembly", Model, &["NAME"], ""),
    read("*End Assembly", Model, &[], ""),
    read(
        "*Instance",
        Model,
        &["NAME", "PART"],
        "translation and rotation data lines; sets and surfaces qualified as Instance.Name",
    ),
    read("*End Instance", Model, &[], ""),
    read("*Node", Model, &["NSET"], "labels 1 to 2^63 - 1"),
    read(
        "*Element",
        Model,
        &["TYPE", "ELSET"],
        "C3D8R, C3D8, CPS4R, B21, B31, SPRINGA, DASHPOTA, MASS, ROTARYI, R2D2, R3D4",
    ),
    read("*Nset", Model, &["NSET", "GENERATE", "INSTANCE", "INTERNAL", "UNSORTED"], ""),
    read("*Elset", Model, &["ELSET", "GENERATE", "INSTANCE", "INTERNAL", "UNSORTED"], ""),
    read(
        "*Surface",
        Model,
        &["NAME", "TYPE", "INTERNAL"],
        "ELEMENT (faces S1..S6, edges S1..S4, SPOS/SNEG; an element or set without a face: its exposed C3D8R/C3D8/CPS4R faces) or NODE",
    ),
    read(
        "*Solid Section",
        Model,
        &["ELSET", "MATERIAL", "CONTROLS"],
        "data line: plane-stress thickness; controls= names a *Section Controls",
    ),
    read(
        "*Section Controls",
        Model,
        &[
            "NAME",
            "HOURGLASS",
            "KINEMATIC SPLIT",
            "ELEMENT DELETION",
            "MAX DEGRADATION",
            "DISTORTION CONTROL",
            "LENGTH RATIO",
            "SECOND ORDER ACCURACY",
            "WEIGHT FACTOR",
        ],
        "hourglass=STIFFNESS and the hourglass scale factor (data field 1) of C3D8R/CPS4R sections; RELAX STIFFNESS, ENHANCED, VISCOUS and COMBINED are read as railfe's stiffness control, the other controls (kinematic split, element deletion, distortion control, second order accuracy) and scale factors are skipped, each with a warning",
    ),
    read(
        "*Beam Section",
        Model,
        &["ELSET", "MATERIAL", "SECTION", "TEMPERATURE"],
        "RECT, I, CIRC",
    ),
    read("*Mass", Model, &["ELSET"], ""),
    read("*Rotary Inertia", Model, &["ELSET"], "positive semi-definite tensor"),
    read("*Spring", Model, &["ELSET"], "SPRINGA, linear"),
    read("*Dashpot", Model, &["ELSET"], "DASHPOTA, linear; in the stable increment with the springs between the same nodes (damped limit)"),
    read(
        "*Rigid Body",
        Model,
        &["REF NODE", "ELSET", "TIE NSET", "PIN NSET"],
        "a body without mass needs every dof of its reference node prescribed; R2D2/R3D4 elements must belong to one",
    ),
    read("*Material", Model, &["NAME"], ""),
    read("*Density", Model, &[], ""),
    read("*Elastic", Model, &["TYPE"], "ISOTROPIC"),
    read(
        "*Damping",
        Model,
        &["ALPHA", "BETA", "COMPOSITE"],
        "mass-proportional alpha (beta and composite must be 0)",
    ),
    read("*Plastic", Model, &["HARDENING"], "Mises, ISOTROPIC (tabular) or KINEMATIC"),
    read("*Drucker Prager", Model, &["SHEAR CRITERION"], "LINEAR"),
    read("*Drucker Prager Hardening", Model, &["TYPE"], "COMPRESSION, TENSION, SHEAR"),
    read(
        "*Amplitude",
        Any,
        &["NAME", "DEFINITION", "TIME"],
        "TABULAR, SMOOTH STEP; step or total time",
    ),
    read(
        "*Initial Conditions",
        Model,
        &["TYPE"],
        "VELOCITY; DISPLACEMENT (the CalculiX form) only with zero values",
    ),
    read("*Surface Interaction", Model, &["NAME"], ""),
    read(
        "*Friction",
        Model,
        &["SLIP TOLERANCE"],
        "Coulomb mu; slip tolerance= (ABAQUS/Standard only) is accepted and has no effect",
    ),
    read(
        "*Surface Behavior",
        Model,
        &["PRESSURE-OVERCLOSURE", "NO SEPARATION", "WHEEL RADIUS", "RAIL SURFACE", "CONTACT POINT"],
        "HARD (penalty), TABULAR, railfe HERTZ (rail surface=HERMITE or LINEAR, contact point=DEFORMED or REFERENCE: 3D wheel)",
    ),
    read(
        "*Contact Pair",
        Any,
        &["INTERACTION", "MECHANICAL CONSTRAINT", "CPSET", "TYPE"],
        "penalty (KINEMATIC is read as penalty with a warning); node-to-surface",
    ),
    read("*Contact Controls", Any, &["SCALE PENALTY", "CPSET"], "scale penalty="),
    read("*Tie", Model, &["NAME", "ADJUST", "POSITION TOLERANCE"], ""),
    read(
        "*Coupling",
        Model,
        &["CONSTRAINT NAME", "REF NODE", "SURFACE"],
        "kinematic only (followed by *Kinematic)",
    ),
    read("*Kinematic", Model, &[], ""),
    read("*MPC", Model, &[], "BEAM, TIE"),
    read(
        "*Equation",
        Model,
        &[],
        "linear constraints: number of terms, then node (or node set), dof, coefficient; the first dof is eliminated (chains resolved) in explicit and *Frequency steps, its mass lumped on the others",
    ),
    read(
        "*Pre-tension Section",
        Any,
        &["ELEMENT", "NODE", "SURFACE"],
        "element= form on a B21/B31/SPRINGA bolt (model data)",
    ),
    read(
        "*Rail Irregularity",
        Model,
        &["TYPE", "PAIR"],
        "railfe extension: COSINE DIP, TABLE, JOINT or STEP",
    ),
    read(
        "*Boundary",
        Any,
        &["TYPE", "AMPLITUDE", "OP", "FIXED"],
        "DISPLACEMENT, VELOCITY; ENCASTRE, PINNED, XSYMM ...",
    ),
    read(
        "*Restart",
        Any,
        &[
            "WRITE",
            "READ",
            "FREQUENCY",
            "NUMBER INTERVAL",
            "TIME MARKS",
            "OVERLAY",
            "STEP",
            "INC",
            "END STEP",
            "TIME INTERVAL",
        ],
        "write with frequency=N (every N increments) or number interval=N (N evenly spaced times per step; default 1), each point overwriting the last (overlay); continue with `railfe run DECK --restart`; read: refused (use --restart); time marks, step, inc, end step, time interval: warned, not used",
    ),
    // ----- history data -----
    read(
        "*Step",
        Model,
        &["NAME", "NLGEOM", "INC", "PERTURBATION"],
        "optional description data line; nlgeom=YES (or bare nlgeom) is read as small strain with a warning; perturbation for *Frequency steps",
    ),
    read("*End Step", Step, &[], ""),
    read(
        "*Dynamic",
        Step,
        &["EXPLICIT", "DIRECT USER CONTROL", "ELEMENT BY ELEMENT"],
        "EXPLICIT only; data: [fixed increment], time period, , [maximum increment: caps the automatic increment]",
    ),
    read(
        "*Frequency",
        Step,
        &["EIGENSOLVER", "NORMALIZATION", "SIM", "ACOUSTIC COUPLING", "STORAGE"],
        "LANCZOS; modes are written mass-normalised (normalization=DISPLACEMENT with a warning); sim and acoustic coupling have no effect",
    ),
    read("*Bulk Viscosity", Step, &[], "linear and quadratic coefficients"),
    read(
        "*Global Damping",
        Any,
        &["ALPHA", "BETA", "FIELD"],
        "mass-proportional alpha (1/s) for every node and rigid body, in force from here until redefined (model data: from the first step); beta must be 0",
    ),
    read(
        "*Fixed Mass Scaling",
        Step,
        &["ELSET", "FACTOR", "DT", "TYPE"],
        "at the step start: the continuum elements' mass times factor=, then to the target dt= (type=BELOW MIN, UNIFORM, SET EQUAL DT); carried over until a step defines its own",
    ),
    read(
        "*Variable Mass Scaling",
        Step,
        &["ELSET", "DT", "TYPE", "FREQUENCY", "NUMBER INTERVAL"],
        "to the target dt= at the step start and every frequency= increments (or number interval= times), from the deformed geometry",
    ),
    read("*Cload", Step, &["AMPLITUDE", "OP"], ""),
    read("*Dload", Step, &["AMPLITUDE", "OP"], "GRAV, BX, BY, BZ, P1..P6"),
    read("*Dsload", Step, &["AMPLITUDE", "OP"], "P"),
    read(
        "*Output",
        Step,
        &[
            "FIELD",
            "HISTORY",
            "FREQUENCY",
            "NUMBER INTERVAL",
            "TIME INTERVAL",
            "VARIABLE",
            "OP",
            "TIME MARKS",
            "ENVELOPE",
        ],
        "written at the first increment at or after each output time (time marks=YES with a warning); railfe extension `envelope` (field output): the step's envelope of MISES, PEEQ and |U|, `<job>_envelope.pvd`",
    ),
    read(
        "*Node Output",
        Step,
        &["NSET", "REDUCE", "VARIABLE"],
        "U, UR, V, VR, A, AR, RF, RM and components; other variables are skipped with a warning",
    ),
    read(
        "*Element Output",
        Step,
        &["ELSET", "DIRECTIONS", "REDUCE", "VARIABLE"],
        "S and components, MISES, PEEQ, SF; E, LE, PE and components (continuum elements; LE is the small strain E, with a warning: the elements are small-strain); other variables are skipped with a warning",
    ),
    read(
        "*Energy Output",
        Step,
        &["VARIABLE"],
        "ALLKE, ALLIE, ALLSE, ALLAE, ALLVD, ALLPD, ALLFD, ALLWK, ETOTAL; others skipped with a warning",
    ),
    read(
        "*Contact Output",
        Step,
        &["CPSET", "MASTER", "SLAVE"],
        "history CFN, CFS, CPRESS, COPEN; field CFORCE; others skipped with a warning",
    ),
    read(
        "*Bolt Load",
        Step,
        &["NAME", "ELSET", "FIX", "AMPLITUDE"],
        "railfe extension: bolt pretension force, or fix",
    ),
    // ----- accepted with a warning -----
    warned("*Node File", LEGACY_OUTPUT),
    warned("*El File", LEGACY_OUTPUT),
    warned("*Node Print", LEGACY_OUTPUT),
    warned("*El Print", LEGACY_OUTPUT),
    warned("*File Output", LEGACY_OUTPUT),
    warned("*Contact File", LEGACY_OUTPUT),
    warned("*Contact Print", LEGACY_OUTPUT),
    warned("*Energy File", LEGACY_OUTPUT),
    warned("*Energy Print", LEGACY_OUTPUT),
    warned("*Section Print", LEGACY_OUTPUT),
    warned("*Section File", LEGACY_OUTPUT),
    warned("*Modal File", LEGACY_OUTPUT),
    warned("*Modal Print", LEGACY_OUTPUT),
    warned(
        "*Incrementation Output",
        "skipped: the increment history is in the .sta file and summary.json",
    ),
    warned("*Monitor", "skipped: railfe prints its own progress"),
    warned("*Print", "skipped: printout controls have no effect in railfe"),
    warned("*Diagnostics", "skipped: railfe reports its own diagnostics"),
    // ----- refused -----
    rejected(
        "*Contact",
        "general contact is not implemented: define *Contact Pair with slave and master surfaces",
    ),
    rejected("*Contact Inclusions", "general contact is not implemented: use *Contact Pair"),
    rejected("*Contact Property Assignment", "general contact is not implemented: use *Contact Pair"),
    rejected(
        "*Static",
        "static steps are not implemented: railfe runs *Dynamic, Explicit and *Frequency steps",
    ),
    rejected(
        "*Dynamic Temperature-displacement",
        "coupled thermal analysis is not implemented",
    ),
    rejected(
        "*Coupled Temperature-displacement",
        "coupled thermal analysis is not implemented",
    ),
    rejected("*Heat Transfer", "thermal analysis is not implemented"),
    rejected(
        "*Steady State Dynamics",
        "steady-state (harmonic) dynamics is not implemented: run *Dynamic, Explicit or *Frequency",
    ),
    rejected("*Modal Dynamic", "modal dynamics is not implemented: run *Dynamic, Explicit"),
    rejected("*Buckle", "buckling steps are not implemented"),
    rejected(
        "*User Material",
        "user material subroutines (UMAT/VUMAT) cannot run in railfe: use *Elastic with *Plastic or *Drucker Prager",
    ),
    rejected("*Depvar", "solution-dependent state variables belong to user materials, which railfe cannot run"),
    rejected("*Damage Initiation", "material damage is not implemented"),
    rejected("*Damage Evolution", "material damage is not implemented"),
    rejected("*Rate Dependent", "rate-dependent plasticity is not implemented"),
    rejected("*Hyperelastic", "hyperelasticity is not implemented"),
    rejected("*Viscoelastic", "viscoelasticity is not implemented"),
    rejected("*Expansion", "thermal expansion is not implemented"),
    rejected("*Conductivity", "thermal analysis is not implemented"),
    rejected("*Specific Heat", "thermal analysis is not implemented"),
    rejected("*Inelastic Heat Fraction", "thermal analysis is not implemented"),
    rejected("*Orientation", "material orientations are not implemented (materials are isotropic)"),
    rejected("*Shell Section", "shell elements are not implemented"),
    rejected("*Membrane Section", "membrane elements are not implemented"),
    rejected("*Cohesive Section", "cohesive elements are not implemented"),
    rejected(
        "*Connector Section",
        "connector elements are not implemented: use SPRINGA/DASHPOTA, *MPC or *Coupling",
    ),
    rejected("*Connector Behavior", "connector elements are not implemented"),
    rejected(
        "*Distributing Coupling",
        "distributing couplings are not implemented: use *Coupling with *Kinematic",
    ),
    rejected("*Transform", "local nodal coordinate systems are not implemented"),
    rejected("*Temperature", "temperature loading is not implemented"),
];

/// Upper case with every blank removed: the form names are compared in.
fn squeeze(s: &str) -> String {
    s.chars()
        .filter(|c| !c.is_whitespace())
        .flat_map(char::to_uppercase)
        .collect()
}

/// The one name of `names` that `written` spells, blanks ignored: an exact match, else the
/// only name it abbreviates. `Err` lists the names an ambiguous abbreviation fits.
fn resolve<'a, T>(
    written: &str,
    items: impl Iterator<Item = (&'a str, T)> + Clone,
) -> Result<Option<T>, Vec<&'a str>> {
    let w = squeeze(written);
    if w.is_empty() {
        return Ok(None);
    }
    if let Some((_, t)) = items.clone().find(|(n, _)| squeeze(n) == w) {
        return Ok(Some(t));
    }
    let mut fits: Vec<(&str, T)> = items.filter(|(n, _)| squeeze(n).starts_with(&w)).collect();
    match fits.len() {
        0 => Ok(None),
        1 => Ok(fits.pop().map(|(_, t)| t)),
        _ => Err(fits.into_iter().map(|(n, _)| n).collect()),
    }
}

/// The keyword a written name (without its star) stands for.
pub fn find(written: &str) -> Result<Option<&'static KeywordSpec>, Vec<&'static str>> {
    resolve(
        written,
        KEYWORDS.iter().map(|s| (s.name.trim_start_matches('*'), s)),
    )
}

/// The parameter of `allowed` a written parameter name stands for.
pub fn find_param(
    written: &str,
    allowed: &'static [&'static str],
) -> Result<Option<&'static str>, Vec<&'static str>> {
    resolve(written, allowed.iter().map(|&a| (a, a)))
}

/// An option of `options` a written parameter value stands for (values may be abbreviated
/// too, "in most cases" as the syntax rules put it).
pub fn find_option<'a>(written: &str, options: &[&'a str]) -> Option<&'a str> {
    resolve(written, options.iter().map(|&o| (o, o)))
        .ok()
        .flatten()
}

/// Give a block its keyword's canonical key and parameter names. Unknown keywords stay as
/// written (the reader refuses them); ambiguous abbreviations are refused here.
pub fn canonicalize(b: &mut Block) -> Result<(), DeckError> {
    let spec = match find(&b.kw.key) {
        Ok(Some(spec)) => spec,
        Ok(None) => return Ok(()),
        Err(fits) => {
            return Err(b.error(format!(
                "keyword *{} is ambiguous: it abbreviates {}",
                b.kw.name,
                fits.join(", ")
            )))
        }
    };
    b.kw.key = spec.key();
    b.spec = Some(spec);
    let Some(allowed) = spec.params else {
        return Ok(());
    };
    for i in 0..b.kw.params.len() {
        match find_param(&b.kw.params[i].key, allowed) {
            Ok(Some(canonical)) => b.kw.params[i].key = canonical.to_string(),
            Ok(None) => {} // refused by the keyword's parameter check, with the allowed list
            Err(fits) => {
                let fits: Vec<String> = fits.iter().map(|f| f.to_ascii_lowercase()).collect();
                return Err(b.error(format!(
                    "parameter '{}' is ambiguous: it abbreviates {}",
                    b.kw.params[i].key.to_ascii_lowercase(),
                    fits.join(", ")
                )));
            }
        }
    }
    Ok(())
}

/// The names of the keywords railfe honours, for messages.
pub fn honoured_names() -> Vec<&'static str> {
    let mut names: Vec<&str> = KEYWORDS
        .iter()
        .filter(|s| s.support == Support::Honoured)
        .map(|s| s.name)
        .collect();
    names.sort_unstable_by_key(|n| n.to_ascii_uppercase());
    names
}

/// The keyword list as a Markdown table (honoured, then warned, then refused keywords, each
/// group in alphabetical order), as README.md shows it.
pub fn markdown_table() -> String {
    let mut rows: Vec<&KeywordSpec> = KEYWORDS.iter().collect();
    rows.sort_by_key(|s| (s.support, s.name.to_ascii_uppercase()));
    let mut out = String::from(
        "| keyword | where | railfe | parameters | notes |\n| --- | --- | --- | --- | --- |\n",
    );
    for s in rows {
        let level = match s.level {
            Level::Model => "model data",
            Level::Step => "step",
            Level::Any => "anywhere",
        };
        let support = match s.support {
            Support::Honoured => "read",
            Support::Warned => "warned, skipped",
            Support::Rejected => "refused",
        };
        let params = match s.params {
            Some(p) => p
                .iter()
                .map(|p| p.to_ascii_lowercase())
                .collect::<Vec<_>>()
                .join(", "),
            None => String::new(),
        };
        out.push_str(&format!(
            "| `{}` | {level} | {support} | {} | {} |\n",
            s.name,
            params,
            s.note.replace('|', "\\|")
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_match_without_blanks_and_by_unambiguous_abbreviation() {
        let key = |w: &str| find(w).unwrap().map(|s| s.name);
        assert_eq!(key("ENDSTEP"), Some("*End Step"));
        assert_eq!(key("end  step"), Some("*End Step"));
        assert_eq!(key("Solid Section"), Some("*Solid Section"));
        assert_eq!(key("SOLIDSECTION"), Some("*Solid Section"));
        assert_eq!(key("Dens"), Some("*Density"));
        // an exact name wins over the longer names it is a prefix of
        assert_eq!(key("Node"), Some("*Node"));
        assert_eq!(key("Element"), Some("*Element"));
        assert_eq!(key("EL FILE"), Some("*El File"));
        assert_eq!(key("No Such Thing"), None);
        let fits = find("End").unwrap_err();
        assert!(
            fits.contains(&"End Step") && fits.contains(&"End Part"),
            "{fits:?}"
        );
    }

    #[test]
    fn parameters_resolve_the_same_way() {
        let output = find("Output").unwrap().unwrap().params.unwrap();
        assert_eq!(
            find_param("TIMEINTERVAL", output),
            Ok(Some("TIME INTERVAL"))
        );
        assert_eq!(find_param("TIME INT", output), Ok(Some("TIME INTERVAL")));
        assert_eq!(find_param("TIMEINT", output), Ok(Some("TIME INTERVAL")));
        assert_eq!(find_param("TIMEMARKS", output), Ok(Some("TIME MARKS")));
        assert_eq!(find_param("FIELD", output), Ok(Some("FIELD")));
        assert!(find_param("TIME", output).is_err());
        assert!(find_param("F", output).is_err());
        assert_eq!(find_param("COLOUR", output), Ok(None));
        assert_eq!(
            find_option("RELAX  STIFF", &["STIFFNESS", "RELAX STIFFNESS"]),
            Some("RELAX STIFFNESS")
        );
    }

    #[test]
    fn every_name_and_parameter_is_unique_and_well_formed() {
        for (i, a) in KEYWORDS.iter().enumerate() {
            assert!(a.name.starts_with('*'), "{}", a.name);
            for b in &KEYWORDS[i + 1..] {
                assert_ne!(squeeze(a.name), squeeze(b.name), "{} twice", a.name);
            }
            for (j, p) in a.params.unwrap_or(&[]).iter().enumerate() {
                assert_eq!(normalize(p), *p, "{}: {p}", a.name);
                for q in &a.params.unwrap_or(&[])[j + 1..] {
                    assert_ne!(squeeze(p), squeeze(q), "{}: {p} twice", a.name);
                }
            }
            if a.support != Support::Honoured {
                assert!(!a.note.is_empty(), "{} needs its reason", a.name);
            }
        }
    }
}
