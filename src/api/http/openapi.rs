//! `GET /openapi.json`: the OpenAPI 3.1 contract of every REST route. The routes'
//! own `utoipa::path` annotations and the types' schemas give the shapes; this
//! file adds what holds for every operation (the request id header, 400 for an
//! unknown query parameter, 500 with its generic message, 503 while shutting
//! down), the links that let a client walk from a new resource to the operations
//! that take its id, and what depends on the server's configuration (its limit on
//! runs, whether a bearer token is required). The dashboard's HTML pages and
//! assets are not part of the API.

use super::extract::{NoParams, Query};
use crate::api::Service;
use axum::extract::State;
use axum::http::header;
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use serde_json::{json, Value};

pub(super) fn router() -> Router<Service> {
    Router::new().route("/openapi.json", get(openapi_json))
}

/// The annotated routes and their schemas.
#[derive(utoipa::OpenApi)]
#[openapi(
    info(title = "pathlab", description = "Path-planning experiments for mobile robots: worlds, \
        experiment jobs, stored runs, Pareto fronts, t-tests, plots. When the server has a \
        token, mutating routes need `Authorization: Bearer <token>`. Every response carries \
        `x-request-id` (the client's, if it sent a sane one)."),
    paths(super::ops::healthz, super::ops::readyz, super::ops::metrics, openapi_json,
        super::worlds::list_worlds, super::worlds::create_world, super::worlds::get_world,
        super::plots::world_map, super::experiments::list_experiments,
        super::experiments::submit_experiment, super::experiments::get_experiment,
        super::experiments::cancel_experiment, super::experiments::experiment_events,
        super::results::list_runs, super::results::runs_csv, super::results::pareto,
        super::results::ttests, super::results::stats, super::results::barn, super::plots::paths_plot, super::plots::pareto_plot,
        super::plots::metrics_plot, super::planning::plan, super::planning::evaluate, super::paper::paper,
        super::maps::create_map, super::maps::list_maps, super::maps::get_map, super::maps::map_svg,
        super::maps::map_png, super::maps::plan_path),
    // The schemas that only query parameters name (utoipa collects the others).
    components(schemas(super::ErrorBody, pathlab_core::experiment::Metric, pathlab_core::experiment::MetricSet,
        crate::job::Status, crate::job::ProgressEvent, crate::api::types::WorldId, crate::api::types::PlannerName, crate::api::types::PlannerLabel,
        super::results::Include, super::plots::Flag, super::worlds::Poses, super::worlds::PresetName,
        super::maps::AlgorithmName, pathlab_core::paths::Unknown))
)]
struct ApiDoc;

#[utoipa::path(get, path = "/openapi.json", tag = "operations",
    responses((status = 200, description = "This document", content_type = "application/json", body = Object)))]
pub(super) async fn openapi_json(State(service): State<Service>, _: Query<NoParams>) -> Response {
    (
        [(header::CONTENT_TYPE, "application/json")],
        document(&service).to_string(),
    )
        .into_response()
}

/// The document for this server's configuration.
pub fn document(service: &Service) -> Value {
    use utoipa::OpenApi as _;
    let mut doc = serde_json::to_value(ApiDoc::openapi()).expect("the document serialises");
    doc["components"]["securitySchemes"] = json!({"bearer": {"type": "http", "scheme": "bearer"}});
    let max_runs = service.limits.runs_per_experiment.min(u64::from(u32::MAX));
    let spec = &mut doc["components"]["schemas"]["ExperimentSpec"]["properties"];
    spec["runs"]["maximum"] = json!(max_runs);
    // utoipa has no uniqueItems; the service refuses a world or planner listed twice.
    spec["worlds"]["uniqueItems"] = json!(true);
    spec["planners"]["uniqueItems"] = json!(true);
    spec["seeds"]["uniqueItems"] = json!(true);
    spec["seeds"]["items"] = json!({"type": "integer", "minimum": 0, "maximum": u64::MAX});
    // A map upload's parts are yaml, image and name; any other part is refused.
    doc["components"]["schemas"]["MapUpload"]["additionalProperties"] = json!(false);
    // A world upload's parts are sdf and reference_npy; any other part is refused.
    doc["components"]["schemas"]["WorldUpload"]["additionalProperties"] = json!(false);
    let error = json!({"application/json": {"schema": {"$ref": "#/components/schemas/ErrorBody"}}});
    doc["components"]["headers"] = json!({"RequestId": {"description": "The request's id: the \
        client's x-request-id if it sent a sane one (1 to 128 letters, digits, '-', '_', '.', \
        ':'), else a new one", "schema": {"type": "string"}, "required": true}});
    let request_id = json!({"x-request-id": {"$ref": "#/components/headers/RequestId"}});
    let Some(paths) = doc["paths"].as_object_mut() else {
        return doc;
    };
    for item in paths.values_mut() {
        let Some(operations) = item.as_object_mut() else {
            continue;
        };
        for (method, op) in operations.iter_mut() {
            let mutating = method == "post";
            let responses = &mut op["responses"];
            let mut add = |status: &str, description: &str| {
                if responses.get(status).is_none() {
                    responses[status] = json!({"description": description, "content": error});
                }
            };
            add("400", "Unknown query parameter, or a bad value");
            add(
                "500",
                "The server failed; the message names only the request id, the log has the detail",
            );
            if mutating {
                add("503", "Shutting down");
                if service.token.is_some() {
                    add("401", "Token missing or wrong");
                }
            }
            if !mutating || service.token.is_none() {
                if let Some(o) = op.as_object_mut() {
                    o.remove("security");
                }
            }
            if let Some(all) = op["responses"].as_object_mut() {
                for response in all.values_mut() {
                    response["headers"] = request_id.clone();
                }
            }
        }
    }
    // An SDF world may come as application/xml or text/xml.
    if let Some(content) = doc
        .pointer_mut("/paths/~1v1~1worlds/post/requestBody/content")
        .and_then(Value::as_object_mut)
    {
        if let Some(xml) = content.get("application/xml").cloned() {
            content.insert("text/xml".into(), xml);
        }
    }
    // Each server-sent event (OpenAPI 3.1 reading: the schema is one event).
    if let Some(sse) = doc.pointer_mut(
        "/paths/~1v1~1experiments~1{id}~1events/get/responses/200/content/text~1event-stream",
    ) {
        sse["schema"] = json!({
            "type": "object",
            "required": ["event", "data"],
            "properties": {
                "event": {"type": "string", "enum": ["progress", "end"]},
                "data": {"type": "string", "contentMediaType": "application/json",
                    "contentSchema": {"$ref": "#/components/schemas/ProgressEvent"},
                    "description": "The experiment's id, status and counts as JSON"},
                "id": {"type": "string"},
                "retry": {"type": "integer"}
            }
        });
    }
    add_links(&mut doc);
    for_generators(&mut doc);
    doc
}

/// utoipa writes a defaulted field whose type is another schema as a
/// one-element `oneOf` beside the `default`, which client generators refuse
/// (openapi-python-client drops the schema and every operation that names it).
/// Rewritten as OpenAPI 3.1 reads the same thing: a `$ref` with its siblings
/// for an enum or scalar; for an object, `allOf` of the one reference with the
/// default said in the description (every field of the object has its own
/// default in its schema, so an omitted object means "all defaults").
fn for_generators(doc: &mut Value) {
    let schemas = doc["components"]["schemas"].clone();
    let is_object = |reference: &str| {
        let name = reference.rsplit('/').next().unwrap_or_default();
        schemas[name]["type"] == "object"
    };
    fn walk(node: &mut Value, is_object: &dyn Fn(&str) -> bool) {
        match node {
            Value::Object(map) => {
                let single = map
                    .get("oneOf")
                    .and_then(Value::as_array)
                    .filter(|one| one.len() == 1)
                    .and_then(|one| one[0].as_object())
                    .cloned();
                if let Some(inner) = single {
                    map.remove("oneOf");
                    let reference = inner.get("$ref").and_then(Value::as_str).unwrap_or("");
                    if let Some(description) = inner.get("description") {
                        map.insert("description".into(), description.clone());
                    }
                    if is_object(reference) {
                        if map.remove("default").is_some() {
                            let said = map
                                .get("description")
                                .and_then(Value::as_str)
                                .unwrap_or("")
                                .trim_end()
                                .to_string();
                            let sep = if said.is_empty() { "" } else { " " };
                            map.insert(
                                "description".into(),
                                json!(format!("{said}{sep}Omitted: every field its own default.")),
                            );
                        }
                        map.insert("allOf".into(), json!([{"$ref": reference}]));
                    } else {
                        for (k, v) in inner {
                            map.entry(k).or_insert(v);
                        }
                    }
                }
                if let Some(names) = enum_varnames(map) {
                    map.insert("x-enum-varnames".into(), names);
                }
                for value in map.values_mut() {
                    walk(value, is_object);
                }
            }
            Value::Array(items) => {
                for item in items {
                    walk(item, is_object);
                }
            }
            _ => {}
        }
    }
    walk(doc, &is_object);
}

/// The member names of a string enum, for generators that would otherwise
/// make them up and collide (`psofs` and `psofs+` both become `PSOFS` in
/// openapi-python-client): upper case, `+` as `_PLUS`, any other sign `_`.
fn enum_varnames(schema: &serde_json::Map<String, Value>) -> Option<Value> {
    let values = schema.get("enum")?.as_array()?;
    let names: Vec<String> = values
        .iter()
        .map(|v| {
            let text = v.as_str()?;
            let mut name = String::new();
            for c in text.chars() {
                match c {
                    '+' => name.push_str("_PLUS"),
                    c if c.is_ascii_alphanumeric() => name.push(c.to_ascii_uppercase()),
                    _ => name.push('_'),
                }
            }
            if name.starts_with(|c: char| c.is_ascii_digit()) || name.is_empty() {
                name.insert_str(0, "VALUE_");
            }
            Some(name)
        })
        .collect::<Option<_>>()?;
    let mut unique = names.clone();
    unique.sort();
    unique.dedup();
    (unique.len() == names.len()).then(|| json!(names))
}

/// Links from the operations that create a resource to those that take its id.
fn add_links(doc: &mut Value) {
    let id = json!({"id": "$response.body#/id"});
    let with = |extra: Value| {
        let mut p = id.clone();
        p.as_object_mut()
            .expect("an object")
            .extend(extra.as_object().expect("an object").clone());
        p
    };
    let world = "$request.body#/worlds/0";
    let planner = "$request.body#/planners/0";
    let experiment_links = json!({
        "GetExperiment": {"operationId": "get_experiment", "parameters": id},
        "WatchExperiment": {"operationId": "experiment_events", "parameters": id},
        "ListRuns": {"operationId": "list_runs", "parameters": id},
        "RunsCsv": {"operationId": "runs_csv", "parameters": id},
        "ParetoFronts": {"operationId": "pareto", "parameters": id},
        "TTests": {"operationId": "ttests", "parameters": id},
        "PathsPlot": {"operationId": "paths_plot", "parameters": with(json!({"world": world}))},
        "ParetoPlot": {"operationId": "pareto_plot",
            "parameters": with(json!({"world": world, "planner": planner}))},
        "MetricsPlot": {"operationId": "metrics_plot",
            "parameters": with(json!({"world": world, "metric": "length"}))},
        "CancelExperiment": {"operationId": "cancel_experiment", "parameters": id},
    });
    if let Some(r) = doc.pointer_mut("/paths/~1v1~1experiments/post/responses/202") {
        r["links"] = experiment_links;
    }
    let world_links = json!({
        "GetWorld": {"operationId": "get_world", "parameters": id},
        "WorldMap": {"operationId": "world_map", "parameters": id},
    });
    for status in ["200", "201"] {
        if let Some(r) = doc.pointer_mut(&format!("/paths/~1v1~1worlds/post/responses/{status}")) {
            r["links"] = world_links.clone();
        }
    }
}
