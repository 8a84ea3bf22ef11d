// proca as a library: the one header a program includes.
//
//   #include <proca/proca.h>
//
//   const proca::ReferenceMap map = proca::ReferenceMap::Load("maps/slice4");
//   const proca::Retriever retriever = proca::Retriever::Load("maps/slice4-proca");
//   proca::LocalizerConfig config;                 // candidates from the index, refined
//   const proca::Localizer localizer(map, &retriever, config);
//   const proca::Query query("q.jpg", "images/q.jpg", camera);
//   const proca::QueryResult r = localizer.Localize(query);
//   if (r.status == proca::QueryStatus::kRefined) use(r.pose->Rotation(), r.pose->Translation());
//
// Poses are world to camera (x_cam = R x_world + t), as COLMAP's and the
// benchmark's. Bad input — a missing or corrupt map, index or image, a
// config that means nothing — throws proca::InputError, whose message names
// the file (and line) as the command line prints it. A query that cannot be
// localized does not throw: its status says so and its message why.
#pragma once

#include "core/input_error.h"           // InputError
#include "geometry/camera.h"            // Camera (COLMAP's models)
#include "geometry/pose.h"              // Pose: world to camera
#include "geometry/pose_error.h"        // ComputePoseError, the benchmark's thresholds
#include "localization/query_rig.h"     // QueryRig, ReadRigFile, MeasureRig
#include "mapping/map_store.h"          // ReferenceMap
#include "proca/localizer.h"            // Query, QueryResult, Localizer, SequenceLocalizer
#include "proca/localizer_config.h"     // LocalizerConfig and its enums
#include "proca/query_set.h"            // QueriesFromCmuSlice, QueriesFromList
#include "proca/retriever.h"            // Retriever
