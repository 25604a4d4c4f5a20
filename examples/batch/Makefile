# Batch correction of a probe library (README, "Batch correction"). With the tools on PATH:
#
#   make -f examples/batch/Makefile PROBES=DIR OUT=DIR [-j2] [-k]
#
# For every probe DIR/NAME.exr, DIR/NAME.hdr or DIR/NAME.pfm it makes, in OUT/NAME/:
#   range.tsv          the probe's QA row (probe-range --tsv's, with its header), collected into OUT/qa.tsv
#   cut.exr, lights.json       the sun and bright sources cut out (probe-sun-extract, which writes
#                      the QA row too: one read of the probe for the three); with CUT_FORMAT=probe
#                      an .hdr probe's cut map is cut.hdr (its scanlines copied, only the cut
#                      rows encoded, instead of a new zip EXR: the extraction and compensation
#                      of an .hdr probe then cost about a third less), used by every later step
#   compensated.json   the lights with the sun compensated against the clear sky (probe-compensate)
#   reconstructed.json, reconstructed.exr   when DIR/NAME.site exists (probe-reconstruct; the file
#                      holds its options, one per line, e.g. "--place=Bryansk, Russia",
#                      "--date=2024-06-01", "--time=14:30", "--orientation=30")
#   before.exr/.png, after.exr/.png   small renders of a sphere lit by the probe as given and by
#                      the cut probe with its compensated lights (probe-render-sphere); with
#                      PREVIEWS=no only the .exr (no PNG: that saves loading OpenImageIO, ~0.3 s
#                      of CPU a render, for libraries of small probes)
#   rig-TARGET.EXT     with EXPORT=mitsuba,blender,usd,gltf,pbrt (any of them, comma-separated):
#                      the cut probe and its compensated lights as that renderer's scene
#                      (probe-export; pbrt's also writes its equal-area map, rig-pbrt-map.exr)
# Each tool runs on one thread (THREADS=1: make -j gives the parallelism); THREADS=0 lets each
# use every core, for a few large probes made with -j1.
# Every tool writes atomically and .DELETE_ON_ERROR removes what a failed recipe leaves, so an
# interrupted run never leaves a half-written target; make -j2 is safe (no two recipes write one
# file) and a second make does nothing. With -k a probe that fails stops only its own targets;
# OUT/failed/NAME.STEP records each step that failed, with the tool's exit status (`make failed`
# lists them; the tool's reason is on make's standard error). A probe that cannot be read still
# has its row in OUT/qa.tsv, marked "error".
PROBES ?= probes
OUT ?= out
RENDER_SIZE ?= 96
RENDER_SPP ?= 16
PREVIEWS ?= yes
EXPORT ?=
CUT_FORMAT ?= exr
comma := ,
export_targets := $(subst $(comma), ,$(EXPORT))
ext_mitsuba := xml
ext_blender := py
ext_usd := usda
ext_gltf := gltf
ext_pbrt := pbrt
exports_of = $(foreach t,$(export_targets),$(OUT)/$(1)/rig-$(t).$(ext_$(t)))
# Threads per tool: one, since make -j gives the parallelism (a tool's own threads would only
# contend with the other jobs' for the same cores); THREADS=0 (one per core) for a few large
# probes made with -j1.
THREADS ?= 1
threads_opt := --threads $(THREADS)
render = --width $(RENDER_SIZE) --height $(RENDER_SIZE) --spp $(RENDER_SPP) $(threads_opt)

.DELETE_ON_ERROR:
.SUFFIXES:
.SECONDARY:

sources := $(sort $(wildcard $(PROBES)/*.exr $(PROBES)/*.hdr $(PROBES)/*.pfm))
names := $(sort $(basename $(notdir $(sources))))
# The source of probe NAME (EXR first, then HDR, then PFM, when several exist).
src = $(firstword $(wildcard $(PROBES)/$(1).exr $(PROBES)/$(1).hdr $(PROBES)/$(1).pfm))
sites := $(basename $(notdir $(wildcard $(PROBES)/*.site)))
# The cut map of probe NAME: cut.exr, or cut.hdr for an .hdr probe with CUT_FORMAT=probe.
cut_of = $(OUT)/$(1)/cut.$(if $(and $(filter probe,$(CUT_FORMAT)),$(filter %.hdr,$(call src,$(1)))),hdr,exr)
# The PNG preview of render $(2) of probe $(1), if any, and the option that writes it.
png_of = $(if $(filter no,$(PREVIEWS)),,$(OUT)/$(1)/$(2).png)
png_opt = $(if $(filter no,$(PREVIEWS)),,--png $(OUT)/$(1)/$(2).png)

done_of = $(OUT)/$(1)/compensated.json $(OUT)/$(1)/before.exr $(OUT)/$(1)/after.exr \
          $(call png_of,$(1),before) $(call png_of,$(1),after) \
          $(if $(filter $(1),$(sites)),$(OUT)/$(1)/reconstructed.json) $(call exports_of,$(1))

.PHONY: all
all: $(OUT)/qa.tsv $(foreach n,$(names),$(call done_of,$(n)))

# Runs a step; a failure is recorded in OUT/failed/NAME.STEP with the exit status (the file is
# removed when the step succeeds later), its temporary output removed, and the recipe fails
# (make -k goes on elsewhere). $(1): probe name, $(2): step, $(3): command.
step = mkdir -p $(OUT)/failed && { $(3); }; rc=$$?; if [ $$rc -eq 0 ]; then rm -f $(OUT)/failed/$(1).$(2); \
       else rm -f $@.tmp; echo "$(1): $(2) failed (exit $$rc)" > $(OUT)/failed/$(1).$(2); exit 1; fi

# probe-sun-extract of probe $(1), with more options $(2).
extract = probe-sun-extract -q $(threads_opt) $(call src,$(1)) -o $(call cut_of,$(1)) --lights-out $(OUT)/$(1)/lights.json $(2) > /dev/null

define probe_rules
# One read makes the QA row, the cut map and the lights (probe-sun-extract --qa-tsv: the row is
# probe-range --tsv's). A probe that cannot be read (65, 66) still gets its row, marked "error":
# this rule then succeeds, records the extraction's failure and removes an earlier cut map, and
# the next fails.
$(OUT)/$(1)/range.tsv: $(call src,$(1))
	@mkdir -p $$(@D) $(OUT)/failed
	$$(call extract,$(1),--qa-tsv $$@.tmp); rc=$$$$?; f=$(OUT)/failed/$(1).probe-sun-extract; \
	if [ $$$$rc -eq 0 ]; then rm -f $$$$f; elif [ $$$$rc -eq 65 ] || [ $$$$rc -eq 66 ]; then \
	  echo "$(1): probe-sun-extract failed (exit $$$$rc)" > $$$$f; rm -f $(call cut_of,$(1)) $(OUT)/$(1)/lights.json; \
	else rm -f $$@.tmp; echo "$(1): probe-sun-extract failed (exit $$$$rc)" > $$$$f; exit 1; fi; mv $$@.tmp $$@

# Made with the row: this rule only runs the extraction again when they are missing (the input
# could not be read, or they were removed).
$(call cut_of,$(1)) $(OUT)/$(1)/lights.json &: $(OUT)/$(1)/range.tsv
	$$(call step,$(1),probe-sun-extract,{ [ -f $(call cut_of,$(1)) ] && [ -f $(OUT)/$(1)/lights.json ] && [ ! $(call src,$(1)) -nt $(call cut_of,$(1)) ]; } || $$(call extract,$(1)))

$(OUT)/$(1)/compensated.json: $(call cut_of,$(1)) $(OUT)/$(1)/lights.json
	$$(call step,$(1),probe-compensate,probe-compensate -q $(threads_opt) $(call cut_of,$(1)) --lights $(OUT)/$(1)/lights.json --lights-out $$@ > /dev/null)

$(OUT)/$(1)/reconstructed.json $(OUT)/$(1)/reconstructed.exr &: $(call cut_of,$(1)) $(OUT)/$(1)/lights.json $(PROBES)/$(1).site
	$$(call step,$(1),probe-reconstruct,set --; while IFS= read -r a; do set -- "$$$$@" "$$$$a"; done < $(PROBES)/$(1).site; probe-reconstruct -q $(threads_opt) $(call cut_of,$(1)) --lights $(OUT)/$(1)/lights.json -o $(OUT)/$(1)/reconstructed.exr --lights-out $(OUT)/$(1)/reconstructed.json "$$$$@" > /dev/null)

$(OUT)/$(1)/before.exr $(call png_of,$(1),before) &: $(call src,$(1))
	@mkdir -p $$(@D)
	$$(call step,$(1),render-before,probe-render-sphere -q $$< $(render) -o $(OUT)/$(1)/before.exr $(call png_opt,$(1),before) > /dev/null)

$(OUT)/$(1)/after.exr $(call png_of,$(1),after) &: $(call cut_of,$(1)) $(OUT)/$(1)/compensated.json
	$$(call step,$(1),render-after,probe-render-sphere -q $(call cut_of,$(1)) --lights $(OUT)/$(1)/compensated.json $(render) -o $(OUT)/$(1)/after.exr $(call png_opt,$(1),after) > /dev/null)
endef
$(foreach n,$(names),$(eval $(call probe_rules,$(n))))

# One renderer's scene for the cut probe and its compensated lights. $(1): the target, $(2): the
# probe.
define export_rule
$(OUT)/$(2)/rig-$(1).$(ext_$(1)): $(call cut_of,$(2)) $(OUT)/$(2)/compensated.json
	$$(call step,$(2),export-$(1),probe-export -q $(threads_opt) $$< --lights $(OUT)/$(2)/compensated.json --target $(1) $(if $(filter pbrt,$(1)),--copy-map) -o $$@ > /dev/null)
endef
$(foreach t,$(export_targets),$(foreach n,$(names),$(eval $(call export_rule,$(t),$(n)))))

# The set of probes, rewritten only when it changes, so that the QA table follows removals.
$(shell mkdir -p $(OUT) && echo '$(names)' | cmp -s - $(OUT)/probes.list || echo '$(names)' > $(OUT)/probes.list)

# The library's QA table: the header once, then every probe's row, in name order.
$(OUT)/qa.tsv: $(foreach n,$(names),$(OUT)/$(n)/range.tsv) $(OUT)/probes.list
	@mkdir -p $(@D)
	{ head -n 1 $<; for f in $(filter %.tsv,$^); do tail -n +2 "$$f"; done; } > $@.tmp && mv $@.tmp $@

.PHONY: failed
failed:
	@cat $(OUT)/failed/* 2>/dev/null || true
