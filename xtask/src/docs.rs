//! documentation/index.html of an FMU: its ports, generated from the modelDescription.

use std::fmt::Write as _;

use fmi2_export::codegen::ModelDescription;
use fmi2_export::{Causality, VarType};

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

fn type_name(t: VarType) -> &'static str {
    match t {
        VarType::Real => "Real",
        VarType::Integer => "Integer",
        VarType::Boolean => "Boolean",
        VarType::String => "String",
    }
}

/// A self-contained HTML page: one table per causality (parameters, inputs, outputs, others)
/// with name, causality, type, unit, start and description.
pub fn index_html(model: &ModelDescription) -> String {
    let mut html = String::new();
    let title = escape(&model.model_name);
    let _ = writeln!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{title}</title>\n\
         <style>body{{font-family:sans-serif;margin:2em}}table{{border-collapse:collapse}}\
         td,th{{border:1px solid #999;padding:2px 8px;text-align:left}}th{{background:#eee}}</style>\n\
         </head>\n<body>\n<h1>{title}</h1>"
    );
    if let Some(description) = &model.description {
        let _ = writeln!(html, "<p>{}</p>", escape(description));
    }
    let _ = writeln!(
        html,
        "<p>FMI 2.0 Co-Simulation, modelIdentifier <code>{}</code>, GUID <code>{}</code>.</p>",
        escape(&model.model_identifier),
        escape(&model.guid)
    );
    let sections: [(&str, &dyn Fn(Causality) -> bool); 4] = [
        ("Parameters", &|c| {
            matches!(c, Causality::Parameter | Causality::CalculatedParameter)
        }),
        ("Inputs", &|c| c == Causality::Input),
        ("Outputs", &|c| c == Causality::Output),
        ("Other variables", &|c| {
            matches!(c, Causality::Local | Causality::Independent)
        }),
    ];
    for (heading, belongs) in sections {
        let rows: Vec<_> = model
            .variables
            .iter()
            .filter(|v| belongs(v.causality))
            .collect();
        if rows.is_empty() {
            continue;
        }
        let _ = writeln!(
            html,
            "<h2>{heading}</h2>\n<table>\n<tr><th>name</th><th>causality</th><th>type</th>\
             <th>unit</th><th>start</th><th>description</th></tr>"
        );
        for v in rows {
            let _ = writeln!(
                html,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                escape(&v.name),
                causality_name(v.causality),
                type_name(v.var_type),
                escape(v.unit.as_deref().unwrap_or("")),
                escape(v.start.as_deref().unwrap_or("")),
                escape(v.description.as_deref().unwrap_or("")),
            );
        }
        let _ = writeln!(html, "</table>");
    }
    let _ = writeln!(html, "</body>\n</html>");
    html
}
