# Sourced by the GPU benchmarks (scripts/gpu/run-prebuilt.sh resident, bench/ensemble/ensemble-gpu.sh):
# the one definition of their short preparation, which is not measured. Compaction friction 0
# and looser stress and balance tolerances than the presets' (those of the CPU benchmark in
# docs/benchmarks.md), so that the sample is ready in a fraction of a preset's preparation; the
# loading measured after it has the preset's N and a jammed packing.
quick_prep=(--set preparation.friction=0 --set preparation.stress_tolerance=1e-2
            --set preparation.unbalanced_tolerance=1e-3)
