// Every channel stage, one line each, in the order `waggle channel stages`
// lists them: WAGGLE_STAGE(name) names `kStage_name`, a StageEntry defined
// in net/stages/*.cc (see stage_kit.h). No include guard: the includer
// defines WAGGLE_STAGE.
WAGGLE_STAGE(ideal)
WAGGLE_STAGE(range)
WAGGLE_STAGE(bernoulli)
WAGGLE_STAGE(logdistance)
WAGGLE_STAGE(gilbert)
WAGGLE_STAGE(corrupt)
WAGGLE_STAGE(duplicate)
WAGGLE_STAGE(delay)
WAGGLE_STAGE(occlude)
WAGGLE_STAGE(collide)
