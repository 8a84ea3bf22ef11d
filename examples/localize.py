#!/usr/bin/env python3
"""Localizes a CMU-Seasons-layout slice's queries through proca's Python
module and writes the benchmark's submission, as

    proca localize --map MAP --dataset D --slice N --retrieval index --index IDX --out OUT

does with its defaults (the index's top 10, SIFT matched to their 3D points,
RANSAC PnP, refinement): the two submissions are equal byte for byte.

    PYTHONPATH=build/python python3 examples/localize.py \\
        --map MAP --dataset D --slice N --index IDX --out OUT [--pixels]

--pixels hands each query to the localizer as a numpy array (proca.read_image)
instead of its path: a camera's frame would come so. Its SIFT then sees the
RGB's grey, not the JPEG's decoded Y channel, so a pose can differ slightly.
"""
import argparse
import os
import sys

import proca


def inside(path, folder):
    path, folder = os.path.realpath(path), os.path.realpath(folder)
    return path == folder or path.startswith(folder.rstrip(os.sep) + os.sep)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--map", required=True, help="map folder (proca map) or its map.proca")
    parser.add_argument("--dataset", required=True, help="the dataset root (CMU-Seasons layout)")
    parser.add_argument("--slice", required=True, type=int, help="the slice whose queries are localized")
    parser.add_argument("--index", required=True, help="retrieval index folder (proca index)")
    parser.add_argument("--out", required=True, help="submission file: name qw qx qy qz tx ty tz")
    parser.add_argument("--pixels", action="store_true", help="give the localizer pixels, not paths")
    args = parser.parse_args()
    for given in (args.map, args.dataset, args.index):
        if inside(args.out, given):
            sys.exit(f"localize.py: --out {args.out} lies in the input {given}; choose another path")

    try:
        reference_map = proca.ReferenceMap.load(args.map)
        retriever = proca.Retriever.load(args.index)
        localizer = proca.Localizer(reference_map, retriever, proca.LocalizerConfig())
        poses = []
        queries = proca.queries_from_cmu_slice(args.dataset, args.slice)
        for n, query in enumerate(queries, 1):
            if args.pixels:
                query.image = proca.read_image(query.image)
            result = localizer.localize(query)
            if result.pose is not None:  # refined, or the top-1 candidate's (fallback)
                poses.append((query.name, result.pose))
            print(f"[{n}/{len(queries)}] {query.name}: {result.status}", file=sys.stderr)
        proca.write_submission(args.out, poses)
    except proca.InputError as e:
        sys.exit(f"localize.py: {e}")
    print(f"wrote {len(poses)} poses of {len(queries)} queries to {args.out}")


if __name__ == "__main__":
    main()
