// Every block distribution, one line each, in the order `waggle keys` lists
// them: WAGGLE_DISTRIBUTION(name) names `kDistribution_name`, a
// DistributionEntry defined in src/world/distributions/name.cc (see
// world/distribution.h). No include guard: the includer defines
// WAGGLE_DISTRIBUTION.
WAGGLE_DISTRIBUTION(single_source)
WAGGLE_DISTRIBUTION(uniform)
WAGGLE_DISTRIBUTION(two_sources)
WAGGLE_DISTRIBUTION(powerlaw)
