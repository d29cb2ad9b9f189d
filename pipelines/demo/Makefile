SPATE   := ../..
DEM     := $(SPATE)/data/demo/valley.tif
VECTORS := $(addprefix $(SPATE)/data/demo/,reservoir.geojson dam.geojson section.geojson gauges.geojson)
POINTS  := $(SPATE)/data/demo/gauges.geojson
ASSETS  := $(addprefix $(SPATE)/data/demo/,substations.geojson buildings.geojson)
include $(SPATE)/pipelines/rules.mk
