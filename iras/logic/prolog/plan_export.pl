:- module(plan_export,
          [ plan_dict/3,               % +Goal, +Options, -Dict
            goal_plan_dict/3,          % +GoalText, +Options, -Dict
            plan_term_dict/2,          % +Plan, -Dict
            term_json/2,               % +Term, -Json
            action_schemas/1           % -Schemas
          ]).

/** <module> Plans as plain data, for Python and JSON

Turns the ground plan term of planner:plan_result/3 into a dict of atoms,
numbers, lists and dicts that janus hands to Python as plain values:
compound terms become `_{f: Functor, args: Args}`, so nothing is lost and
nothing has to be parsed again. Also exports the STRIPS reading of every
action template (actions:action_semantics/5) for the plan validator.
*/

:- use_module(library(lists), [member/2]).
:- use_module(library(apply), [maplist/3]).
:- use_module(library(pairs), [pairs_keys_values/3]).
:- use_module(library(error), [must_be/2]).
:- use_module(planner, [plan_result/3]).
:- use_module(actions, [action_semantics/5]).
:- use_module(goals, [goal/2]).

%!  goal_plan_dict(+GoalText, +Options, -Dict:dict) is det.
%
%   As plan_dict/3 for the goal GoalText: the name of a goal of goals.pl
%   or the text of a goal term (or list of goal terms).
%
%   ```
%   ?- goal_plan_dict("peg_in_block_clamp", [], D).
%   ```
%
%   @error syntax_error(_) if GoalText is neither a goal name nor a term.
goal_plan_dict(Text, Options, Dict) :-
    text_goal(Text, Goal),
    plan_dict(Goal, Options, Dict).

text_goal(Text, Goal) :-
    (   atom_string(Name, Text), goal(Name, Goal0)
    ->  Goal = Goal0
    ;   term_string(Goal, Text)
    ).

%!  plan_dict(+Goal, +Options, -Dict:dict) is det.
%
%   Plan Goal (planner:plan_result/3) and give the result as a dict: with
%   `ok: true` the keys `actions`, `prior_to`, `variables`, `neq`,
%   `kinematic_constraints`, `links`, `declobbered`, `stats`; with
%   `ok: false` the keys `reason` (text) and `reason_term`.
%
%   ```
%   ?- goals:goal(peg_in_block_clamp, G), plan_dict(G, [], D), D.ok == true.
%   ```
plan_dict(Goal, Options, Dict) :-
    must_be(list, Options),
    plan_result(Goal, Result, Options),
    (   Result = no_plan(Reason)
    ->  format(string(Text), "~p", [Reason]),
        term_json(Reason, RJ),
        Dict = _{ok: false, reason: Text, reason_term: RJ}
    ;   plan_term_dict(Result, Dict0),
        Dict = Dict0.put(ok, true)
    ).

%!  plan_term_dict(+Plan, -Dict:dict) is det.
%
%   Dict is the plain-data form of a ground `plan/5` term.
%
%   ```
%   ?- plan_term_dict(plan([], [], [], [], [actions-0, neq-[], links-[], declobbered-[]]), D).
%   ```
plan_term_dict(plan(Actions, PriorTo, Variables, Kin, Stats), Dict) :-
    must_be(ground, Actions),
    maplist(action_dict, Actions, ADs),
    maplist(pair_list, PriorTo, PTs),
    maplist(var_entry, Variables, VKs, VVs),
    pairs_keys_values(VPairs, VKs, VVs),
    dict_pairs(VDict, _, VPairs),
    maplist(kin_dict, Kin, KDs),
    (   member(neq-Neqs, Stats) -> true ; Neqs = [] ),
    maplist(neq_list, Neqs, NLs),
    (   member(links-Links, Stats) -> true ; Links = [] ),
    maplist(link_dict, Links, LDs),
    (   member(declobbered-Decl, Stats) -> true ; Decl = [] ),
    maplist(decl_dict, Decl, DDs),
    (   member(goal-Goal, Stats) -> true ; Goal = [] ),
    (   member(initial-Init, Stats) -> true ; Init = [] ),
    maplist(term_json, Goal, JGoal),
    maplist(term_json, Init, JInit),
    findall(K-V, ( member(K-V0, Stats),
                   \+ memberchk(K, [neq, links, declobbered, goal, initial]),
                   term_json(V0, V) ), SPairs),
    dict_pairs(SDict, _, SPairs),
    Dict = _{actions: ADs, prior_to: PTs, variables: VDict, neq: NLs,
             kinematic_constraints: KDs, links: LDs, declobbered: DDs, stats: SDict,
             goal: JGoal, initial: JInit}.

action_dict(action(Id, Name, Args, Pre, Add, Del, Unc, Geo), D) :-
    Term =.. [Name|Args],
    format(string(Text), "~q", [Term]),
    maplist(term_json, Args, JArgs),
    maplist(term_json, Pre, JPre),
    maplist(term_json, Add, JAdd),
    maplist(term_json, Del, JDel),
    term_json(Unc, JUnc),
    maplist(term_json, Geo, JGeo),
    D = _{id: Id, name: Name, args: JArgs, text: Text, pre: JPre, add: JAdd, del: JDel,
          uncertainty_check: JUnc, geometric: JGeo}.

pair_list(A-B, [A, B]).
neq_list(neq(A, B), [JA, JB]) :- term_json(A, JA), term_json(B, JB).

var_entry(Name-any, Name, null) :- !.
var_entry(Name-Labels, Name, JLabels) :- maplist(term_json, Labels, JLabels).

kin_dict(kin(A, C), _{action: A, constraint: J, text: Text}) :-
    term_json(C, J),
    format(string(Text), "~q", [C]).

link_dict(link(E, C, S), _{establisher: E, condition: J, consumer: S}) :-
    term_json(C, J).

decl_dict(K-Kind, _{clobberer: K, kind: Kind}).

%!  term_json(+Term, -Json) is det.
%
%   Json is Term as plain data: atoms, numbers and strings stay, lists map
%   element-wise, a compound becomes `_{f: Name, args: Args}`.
%
%   ```
%   ?- term_json(holding(peg, grasp_1, [a-b]), J).
%   J = _{args:[peg, grasp_1, [_{args:[a, b], f:(-)}]], f:holding}.
%   ```
term_json(T, J) :-
    (   var(T)
    ->  J = null
    ;   is_list(T)
    ->  maplist(term_json, T, J)
    ;   atomic(T)
    ->  J = T
    ;   T =.. [F|Args],
        maplist(term_json, Args, JArgs),
        J = _{f: F, args: JArgs}
    ).

%!  action_schemas(-Schemas:list) is det.
%
%   Schemas lists the STRIPS reading of every action rule as dicts with
%   keys `name`, `params` (the name's arguments), `pre`, `add`, `del`;
%   template variables appear as `_{var: N}`.
%
%   ```
%   ?- action_schemas(S), length(S, N), N >= 6.
%   ```
action_schemas(Schemas) :-
    findall(D, ( action_semantics(Name, Pre, Add, Del, _),
                 numbervars(t(Name, Pre, Add, Del), 0, _),
                 Name =.. [F|Ps],
                 maplist(schema_json, Ps, JPs),
                 maplist(schema_json, Pre, JPre),
                 maplist(schema_json, Add, JAdd),
                 maplist(schema_json, Del, JDel),
                 D = _{name: F, params: JPs, pre: JPre, add: JAdd, del: JDel} ),
            Schemas).

schema_json('$VAR'(N), _{var: N}) :- !.
schema_json(T, J) :-
    (   is_list(T)
    ->  maplist(schema_json, T, J)
    ;   atomic(T)
    ->  J = T
    ;   T =.. [F|Args],
        maplist(schema_json, Args, JArgs),
        J = _{f: F, args: JArgs}
    ).
