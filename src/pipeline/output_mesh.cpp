// The job's output mesh for the writers (pipeline.h's output_mesh_data).
#include "curvemesh/pipeline/pipeline.h"

namespace curvemesh {

io::VolumeMeshData output_mesh_data(const PipelineResult& result) {
  io::VolumeMeshData data = result.curving      ? io::to_volume_mesh_data(result.curving->mesh)
                            : result.high_order ? io::to_volume_mesh_data(result.high_order->mesh)
                                                : io::to_volume_mesh_data(result.volume);
  if (result.output_tet_group.size() == data.tets.rows()) data.tet_region = result.output_tet_group;
  if (result.output_triangle_group.size() == data.triangles.rows()) data.triangle_face = result.output_triangle_group;
  data.region_names = result.output_region_names;
  data.face_names = result.output_face_names;
  if (result.partition) data.tet_partition = result.partition->tet_partition;
  return data;
}

}  // namespace curvemesh
