// The one place bond laws are registered: a name and the compiled model for it. Adding a law is one line.
#include <functional>
#include <map>
#include <stdexcept>

#include "engine/core/bond_law_anisotropic.hpp"
#include "engine/core/bond_law_cohesive_brittle.hpp"
#include "engine/core/bond_law_elastoplastic.hpp"
#include "engine/core/bond_law_rate_dependent.hpp"
#include "engine/core/simulation_impl.hpp"

namespace gmdem {
namespace {

using Factory = std::function<std::unique_ptr<Simulation>(const Material&, const specimen::Specimen&,
                                                          const SimulationOptions&)>;

template <class Law>
Factory factory_for() {
    return [](const Material& m, const specimen::Specimen& s,
              const SimulationOptions& o) -> std::unique_ptr<Simulation> {
        if (m.rotations) return std::make_unique<SimulationImpl<Law, true>>(m, s, o);
        return std::make_unique<SimulationImpl<Law, false>>(m, s, o);
    };
}

const std::map<std::string, Factory>& registry() {
    static const std::map<std::string, Factory> laws = {
        {"cohesive-brittle", factory_for<CohesiveBrittleLaw<false>>()},
        {"cohesive-brittle+moments", factory_for<CohesiveBrittleLaw<true>>()},
        {"elastoplastic", factory_for<ElastoplasticLaw>()},
        {"rate-dependent", factory_for<RateDependentBrittleLaw>()},
        {"elastoplastic+rate-dependent", factory_for<RateDependentElastoplasticLaw>()},
        {"anisotropic", factory_for<AnisotropicBrittleLaw>()},
        {"elastoplastic+anisotropic", factory_for<AnisotropicElastoplasticLaw>()},
        {"rate-dependent+anisotropic", factory_for<AnisotropicRateDependentLaw>()},
        {"elastoplastic+rate-dependent+anisotropic", factory_for<AnisotropicRateDependentElastoplasticLaw>()},
    };
    return laws;
}

}  // namespace

std::unique_ptr<Simulation> make_simulation(const Material& m, const specimen::Specimen& s,
                                            const SimulationOptions& o) {
    if (o.threads > 0) omp_set_num_threads(o.threads);
    std::string name = m.bond_law;
    if (name == "cohesive-brittle" && m.moment_transfer) name = "cohesive-brittle+moments";
    if (m.moment_transfer && name != "cohesive-brittle+moments")
        throw std::invalid_argument(
            "parameters.moment_transfer: only bond_law cohesive-brittle carries moments");
    if (m.moment_transfer && !m.rotations)
        throw std::invalid_argument("parameters.moment_transfer needs parameters.rotations = true");
    const auto& laws = registry();
    const auto it = laws.find(name);
    if (it == laws.end())
        throw std::invalid_argument("parameters.bond_law: unknown bond law '" + m.bond_law + "'");
    return it->second(m, s, o);
}

std::vector<std::string> bond_law_names() {
    std::vector<std::string> out;
    for (const auto& [name, f] : registry()) out.push_back(name);
    return out;
}

}  // namespace gmdem
