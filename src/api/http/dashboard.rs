//! The dashboard: HTML pages rendered on the server from the same [`Service`]
//! calls as the JSON API (tables and SVG plots inline, so a page is complete
//! without JavaScript), plus the stylesheet and script they link. The script only
//! adds live progress, cancel, the run filter and the submit form.

use super::extract::{NoParams, Path, Query};
use crate::api::{ApiError, ExperimentQuery, ExperimentView, Service};
use crate::html::{self, esc};
use axum::extract::State;
use axum::http::header;
use axum::response::{Html, IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use std::fmt::Write as _;

/// The dashboard's routes.
pub(super) fn router() -> Router<Service> {
    Router::new()
        .route("/", get(index))
        .route("/experiments/{id}", get(experiment_page))
        .route("/worlds/{id}", get(world_page))
        .route("/paper", get(paper_page))
        .route("/assets/style.css", get(style))
        .route("/assets/app.js", get(script))
}

async fn style() -> Response {
    (
        [(header::CONTENT_TYPE, "text/css; charset=utf-8")],
        html::STYLE,
    )
        .into_response()
}

async fn script() -> Response {
    (
        [(header::CONTENT_TYPE, "text/javascript; charset=utf-8")],
        html::SCRIPT,
    )
        .into_response()
}

fn top() -> &'static str {
    "<header class=\"top\"><a class=\"brand\" href=\"/\">pathlab</a>\
     <a href=\"/#experiments\">experiments</a><a href=\"/#worlds\">worlds</a>\
     <a href=\"/#submit\">submit</a><a href=\"/paper\">the paper</a>\
     <a href=\"/v1/experiments\">API</a></header>"
}

fn progress(v: &ExperimentView, reload: bool) -> String {
    let p = v.progress;
    let failed = if p.failed > 0 {
        format!(" ({} failed)", p.failed)
    } else {
        String::new()
    };
    format!(
        "<span data-watch=\"{}\" data-final=\"{}\" data-reload=\"{reload}\">\
         <span class=\"status\">{}</span> <progress max=\"{}\" value=\"{}\"></progress> \
         <span class=\"count\">{}/{}{failed}</span></span>",
        esc(&v.id),
        v.is_final(),
        v.status.name(),
        p.planned,
        p.done + p.failed,
        p.done,
        p.planned
    )
}

async fn index(
    State(service): State<Service>,
    _: Query<NoParams>,
) -> Result<Html<String>, ApiError> {
    let experiments = service
        .experiments(&ExperimentQuery::default())
        .await?
        .experiments;
    let worlds = service.worlds().await?;
    let mut body = String::from(top());
    body.push_str("<h1>Experiments</h1>\n<section id=\"experiments\">");
    if experiments.is_empty() {
        body.push_str(
            "<p>None yet: submit one below, or with <code>POST /v1/experiments</code>.</p>",
        );
    } else {
        body.push_str(
            "<table class=\"experiments\"><thead><tr><th>id</th><th>worlds</th><th>planners</th>\
             <th>runs</th><th>seed</th><th>progress</th><th>submitted</th><th></th></tr></thead><tbody>\n",
        );
        for v in &experiments {
            let cancel = if v.is_final() {
                String::new()
            } else {
                format!("<button data-cancel=\"{}\">cancel</button>", esc(&v.id))
            };
            let _ = writeln!(
                body,
                "<tr><td><a href=\"/experiments/{0}\">{0}</a></td><td>{1}</td><td>{2}</td><td>{3}</td>\
                 <td>{4}</td><td>{5}</td><td>{6}</td><td>{cancel}</td></tr>",
                esc(&v.id),
                esc(&v.spec.worlds.join(", ")),
                esc(&v.spec.planners.join(", ")),
                v.spec.runs,
                v.spec.seed,
                progress(v, false),
                esc(&v.created_at),
            );
        }
        body.push_str("</tbody></table>");
    }
    body.push_str("</section>\n<h2 id=\"submit\">Submit an experiment</h2>\n");
    body.push_str("<form id=\"submit-form\" class=\"submit\"><fieldset><legend>Worlds</legend>");
    for (i, w) in worlds.iter().enumerate() {
        let _ = write!(
            body,
            "<label><input type=\"checkbox\" name=\"worlds\" value=\"{0}\"{1}> {0}</label>",
            esc(&w.id),
            if i < 3 && w.builtin { " checked" } else { "" }
        );
    }
    body.push_str("</fieldset><fieldset><legend>Planners</legend>");
    for p in crate::planners::names() {
        let checked = matches!(p, "psofs" | "psoa" | "psod");
        let _ = write!(
            body,
            "<label><input type=\"checkbox\" name=\"planners\" value=\"{0}\"{1}> {0}</label>",
            esc(p),
            if checked { " checked" } else { "" }
        );
    }
    body.push_str(
        "</fieldset><label>Runs per world and planner <input type=\"number\" name=\"runs\" \
         value=\"20\" min=\"1\"></label><label>Seed <input type=\"number\" name=\"seed\" value=\"1\" \
         min=\"0\"></label><label>Token (if the server needs one) <input type=\"password\" \
         name=\"token\" autocomplete=\"off\"></label><button type=\"submit\">Submit</button>\
         <p id=\"submit-error\" class=\"error\"></p></form>\n",
    );
    body.push_str("<h2 id=\"worlds\">Worlds</h2><div class=\"worlds\">");
    for w in &worlds {
        let _ = write!(
            body,
            "<figure><a href=\"/worlds/{0}\"><img src=\"/v1/worlds/{0}/map.svg\" alt=\"map of {0}\" \
             loading=\"lazy\"></a><figcaption>{0}{1}: {2} obstacles, {3} walls</figcaption></figure>",
            esc(&w.id),
            if w.builtin { " (built in)" } else { "" },
            w.world.obstacles.len(),
            w.world.walls.len()
        );
    }
    body.push_str("</div>");
    Ok(Html(html::page("pathlab", &body, false)))
}

/// The paper checked number by number: the same report as `pathlab paper --html`
/// (`?runs=N&seed=S` as for `/v1/paper`).
async fn paper_page(
    State(service): State<Service>,
    Query(q): Query<super::paper::PaperQuery>,
) -> Result<Html<String>, ApiError> {
    let report = service.paper(q.runs, q.seed).await?;
    let (runs, seed) = (q.runs, q.seed);
    let body = crate::api::blocking("rendering", move || {
        crate::html::paper_report(&report, runs, seed)
    })
    .await?;
    let body = format!(
        "{}<h1>The paper, checked number by number</h1><p>{}. <a href=\"/v1/paper?runs={runs}&amp;seed={seed}\">JSON</a></p>{body}",
        top(),
        esc(crate::paper::CITATION)
    );
    Ok(Html(html::page("pathlab: the paper checked", &body, false)))
}

async fn world_page(
    State(service): State<Service>,
    Path(id): Path<String>,
    _: Query<NoParams>,
) -> Result<Html<String>, ApiError> {
    let entry = service.world(&id).await?;
    let map = service.map_svg(&id).await?;
    let w = &entry.world;
    let body = format!(
        "{}<h1>World {}</h1><p>bounds [{}, {}] – [{}, {}] m, start ({}, {}), goal ({}, {}), \
         {} obstacles, {} walls. <a href=\"/v1/worlds/{1}\">JSON</a> · \
         <a href=\"/v1/worlds/{1}/map.svg\">SVG</a></p><div class=\"plots\"><figure>{map}</figure></div>",
        top(),
        esc(&entry.id),
        w.bounds.min[0],
        w.bounds.min[1],
        w.bounds.max[0],
        w.bounds.max[1],
        w.start[0],
        w.start[1],
        w.goal[0],
        w.goal[1],
        w.obstacles.len(),
        w.walls.len()
    );
    Ok(Html(html::page(&format!("pathlab: {id}"), &body, false)))
}

async fn experiment_page(
    State(service): State<Service>,
    Path(id): Path<String>,
    _: Query<NoParams>,
) -> Result<Html<String>, ApiError> {
    let view = service.experiment(&id).await?;
    let head = {
        let cancel = if view.is_final() {
            String::new()
        } else {
            format!(" <button data-cancel=\"{}\">cancel</button>", esc(&id))
        };
        format!(
            "{}<h1>Experiment {}</h1><p>{}{cancel}</p><p>{} runs per (world, planner), {}; \
             worlds {}; planners {}; submitted {}.</p><p class=\"downloads\">Download: \
             <a href=\"/v1/experiments/{1}/runs.csv\">runs (CSV)</a>\
             <a href=\"/v1/experiments/{1}/runs?limit=1000\">runs (JSON)</a>\
             <a href=\"/v1/experiments/{1}/pareto\">Pareto fronts (JSON)</a>\
             <a href=\"/v1/experiments/{1}/ttests\">t-tests (JSON)</a>\
             <a href=\"/v1/experiments/{1}\">experiment (JSON)</a></p>",
            top(),
            esc(&id),
            progress(&view, true),
            view.spec.runs,
            crate::experiment::seeds_label(
                view.spec.seed,
                view.spec.seeds.as_deref().unwrap_or_default()
            ),
            esc(&view.spec.worlds.join(", ")),
            esc(&view.spec.planners.join(", ")),
            esc(&view.created_at)
        )
    };
    // A finished experiment's runs never change, so its report is rendered once.
    let report = match service.reports.get(&id).filter(|_| view.is_final()) {
        Some(cached) => cached,
        None => {
            let runs = service.all_runs(&id).await?;
            let worlds = service.experiment_worlds(&id).await?;
            let spec = view.spec.clone();
            let report = crate::api::blocking("rendering", move || {
                // BARN's report too, where the worlds and the rules allow it.
                let barn = crate::barn::scorable(&worlds, &spec.params)
                    .map(|barn_worlds| {
                        let scored = crate::barn::score_runs(&barn_worlds, &spec.planners, &runs);
                        format!("<h1>BARN</h1>{}", html::barn_report(&scored, &[]))
                    })
                    .unwrap_or_default();
                let oracles: Vec<Option<f64>> = worlds
                    .iter()
                    .map(|w| {
                        runs.iter()
                            .find(|r| r.world == w.name)
                            .and_then(|r| r.oracle_length)
                    })
                    .collect();
                let reference = crate::api::results::default_reference(&spec.planners);
                let tables = html::experiment_report(
                    &worlds,
                    &spec.planners,
                    &runs,
                    &oracles,
                    spec.params.planner.oracle_clearance,
                    &reference,
                    0.05,
                );
                std::sync::Arc::new(format!("{tables}{barn}"))
            })
            .await?;
            if view.is_final() {
                service.reports.insert(&id, report.clone());
            }
            report
        }
    };
    let body = format!("{head}{report}");
    Ok(Html(html::page(
        &format!("pathlab: experiment {id}"),
        &body,
        false,
    )))
}
