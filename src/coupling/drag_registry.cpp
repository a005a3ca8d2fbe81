// The one table of drag laws: name → law. Adding a law: a struct with
// `Real operator()(const DragInput&) const` in drag.hpp, an alternative of DragLaw, one row here
// and one case in makeDragLaw.

#include "core/error.hpp"
#include "coupling/drag.hpp"

namespace tubebed::coupling {

const NameRegistry<DragLawKind>& dragLaws() {
    static const NameRegistry<DragLawKind> registry(
        "drag law",
        {
            {"gidaspow", DragLawKind::gidaspow,
             "Ergun (eps <= 0.8) + Wen-Yu (eps > 0.8), as CFDEM codes it (default; the paper's)"},
            {"di_felice", DragLawKind::di_felice,
             "Di Felice 1994: Dallavalle C_d at the superficial slip times eps^-chi(Re)"},
        });
    return registry;
}

DragLaw makeDragLaw(const DragSettings& settings) {
    switch (settings.law) {
    case DragLawKind::gidaspow: {
        GidaspowDrag law;
        law.newton_cap = settings.newton_cap;
        return law;
    }
    case DragLawKind::di_felice:
        return DiFeliceDrag{};
    }
    throw InternalError("drag: unknown law");
}

} // namespace tubebed::coupling
