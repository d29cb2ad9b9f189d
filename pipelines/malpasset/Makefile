SPATE   := ../..
D       := $(SPATE)/data/malpasset
DEM     := $(D)/dem_40m.tif
VECTORS := $(D)/domain.geojson $(D)/reservoir.geojson $(D)/dam.geojson
POINTS  := $(D)/points.geojson
# the gauges against EDF's scale model under the report's gauge table (make report)
REPORT_INCLUDE := gauges.md
include $(SPATE)/pipelines/rules.mk

# the gauges against EDF's scale model (maximum level and arrival time at S6-S14)
EDF := $(SPATE)/data/reference/malpasset_edf_gauges.csv
all: gauges.md
gauges.md: points.csv $(EDF) $(SPATE)/tools/gauge_table.sh
	$(SPATE)/tools/gauge_table.sh points.csv $(EDF) $@.tmp && mv $@.tmp $@ && cat $@
clean: clean-gauges
.PHONY: clean-gauges
clean-gauges:
	rm -f gauges.md
