SPATE := ../..
include $(SPATE)/pipelines/rules.mk
