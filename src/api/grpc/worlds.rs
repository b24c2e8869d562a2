//! `pathlab.v1.Worlds`.

use super::convert::{entry_out, world_in};
use super::proto::worlds_server::Worlds;
use super::{invalid, proto, GrpcApi};
use pathlab_core::import::sdf::{self, PoseSource, Preset};
use tonic::{Request, Response, Status};

#[tonic::async_trait]
impl Worlds for GrpcApi {
    async fn create_world(
        &self,
        request: Request<proto::CreateWorldRequest>,
    ) -> Result<Response<proto::WorldEntry>, Status> {
        let r = request.into_inner();
        let world = match r.source {
            Some(proto::create_world_request::Source::World(w)) => {
                if !r.name.is_empty()
                    || r.start.is_some()
                    || r.goal.is_some()
                    || !r.poses.is_empty()
                    || !r.preset.is_empty()
                    || !r.reference_npy.is_empty()
                {
                    return Err(invalid(
                        "name, start, goal, poses, preset and reference_npy are SDF import options; \
                         a world carries its own",
                    ));
                }
                world_in(w)?
            }
            Some(proto::create_world_request::Source::Sdf(text)) => {
                let poses = match r.poses.as_str() {
                    "" | "state" => PoseSource::State,
                    "model" => PoseSource::Model,
                    other => {
                        return Err(invalid(format!(
                            "poses {other:?} must be \"state\" or \"model\""
                        )))
                    }
                };
                let preset = match r.preset.as_str() {
                    "" => None,
                    name => Some(Preset::parse(name).ok_or_else(|| {
                        invalid(format!(
                            "preset {name:?} is not a preset; expected \"barn\""
                        ))
                    })?),
                };
                let options = sdf::SdfOptions {
                    name: (!r.name.is_empty()).then_some(r.name),
                    start: r.start.map(|p| [p.x, p.y]),
                    goal: r.goal.map(|p| [p.x, p.y]),
                    poses,
                    preset,
                };
                let npy = (!r.reference_npy.is_empty()).then_some(&r.reference_npy[..]);
                self.service
                    .import_sdf_with_reference(&text, &options, npy)?
            }
            None => return Err(invalid("world or sdf is required")),
        };
        let (_, entry) = self.service.create_world(world).await?;
        Ok(Response::new(entry_out(entry)))
    }

    async fn get_world(
        &self,
        request: Request<proto::GetWorldRequest>,
    ) -> Result<Response<proto::WorldEntry>, Status> {
        let entry = self.service.world(&request.into_inner().id).await?;
        Ok(Response::new(entry_out(entry)))
    }

    async fn list_worlds(
        &self,
        request: Request<proto::ListWorldsRequest>,
    ) -> Result<Response<proto::ListWorldsResponse>, Status> {
        let r = request.into_inner();
        let page = self
            .service
            .worlds(
                (r.limit > 0).then_some(r.limit),
                (!r.cursor.is_empty()).then_some(r.cursor.as_str()),
            )
            .await?;
        Ok(Response::new(proto::ListWorldsResponse {
            worlds: page.worlds.into_iter().map(entry_out).collect(),
            next: page.next.unwrap_or_default(),
        }))
    }
}
