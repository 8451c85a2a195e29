//! The equations as a LaTeX `align` environment.

use std::io::{self, Write};

use crate::pipeline::System;
use crate::symbolic::expr::Var;
use crate::symbolic::print::{latex_name, to_latex_with_shared};

pub fn latex(out: &mut dyn Write, system: &System) -> io::Result<()> {
    let coord = |k: u32| latex_name(&system.coords[k as usize].name);
    let names = |var: Var| match var {
        Var::Time => "t".to_string(),
        Var::Coord(k) => coord(k),
        Var::Rate(k) => format!("\\dot{{{}}}", coord(k)),
        Var::State(k) => latex_name(&system.states[k as usize].name),
        Var::Param(j) => latex_name(system.input_name(j)),
    };
    writeln!(
        out,
        "% model {}: M(q) \\ddot{{q}} = f(q, \\dot{{q}}, x, t), \\dot{{x}} = g(q, \\dot{{q}}, x, t), SI units",
        system.name
    )?;
    let n = system.n_coords();
    let mut roots = Vec::new();
    for i in 0..n {
        for j in i..n {
            roots.push((
                format!("M_{{{},{}}}", i + 1, j + 1),
                system.mass_matrix[i * n + j],
            ));
        }
    }
    for (i, c) in system.coords.iter().enumerate() {
        roots.push((
            format!("f_{{{}}} \\, ({})", i + 1, latex_name(&c.name)),
            system.forcing[i],
        ));
    }
    for (s, &g) in system.states.iter().zip(&system.state_rates) {
        roots.push((format!("\\dot{{{}}}", latex_name(&s.name)), g));
    }
    if roots.is_empty() {
        writeln!(out, "% no equations")?;
        return Ok(());
    }
    writeln!(out, "\\begin{{align}}")?;
    write!(
        out,
        "{}",
        to_latex_with_shared(&system.arena, &roots, &names)
    )?;
    writeln!(out, "\\end{{align}}")?;
    Ok(())
}
