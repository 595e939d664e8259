from http import HTTPStatus
from typing import Any
from urllib.parse import quote
from uuid import UUID

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.past_decision_view import PastDecisionView
from ...models.problem import Problem
from ...types import UNSET, Response, Unset


def _get_kwargs(
    decision_id: UUID,
    *,
    explain: bool | Unset = UNSET,
    counterfactuals: bool | Unset = UNSET,
) -> dict[str, Any]:

    params: dict[str, Any] = {}

    params["explain"] = explain

    params["counterfactuals"] = counterfactuals

    params = {k: v for k, v in params.items() if v is not UNSET and v is not None}

    _kwargs: dict[str, Any] = {
        "method": "get",
        "url": "/v1/decisions/{decision_id}".format(
            decision_id=quote(str(decision_id), safe=""),
        ),
        "params": params,
    }

    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> PastDecisionView | Problem | None:
    if response.status_code == 200:
        response_200 = PastDecisionView.from_dict(response.json())

        return response_200

    if response.status_code == 401:
        response_401 = Problem.from_dict(response.json())

        return response_401

    if response.status_code == 403:
        response_403 = Problem.from_dict(response.json())

        return response_403

    if response.status_code == 404:
        response_404 = Problem.from_dict(response.json())

        return response_404

    if response.status_code == 405:
        response_405 = Problem.from_dict(response.json())

        return response_405

    if response.status_code == 414:
        response_414 = Problem.from_dict(response.json())

        return response_414

    if response.status_code == 422:
        response_422 = Problem.from_dict(response.json())

        return response_422

    if response.status_code == 431:
        response_431 = Problem.from_dict(response.json())

        return response_431

    if response.status_code == 500:
        response_500 = Problem.from_dict(response.json())

        return response_500

    if response.status_code == 503:
        response_503 = Problem.from_dict(response.json())

        return response_503

    if response.status_code == 507:
        response_507 = Problem.from_dict(response.json())

        return response_507

    if client.raise_on_unexpected_status:
        raise errors.UnexpectedStatus(response.status_code, response.content)
    else:
        return None


def _build_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Response[PastDecisionView | Problem]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    decision_id: UUID,
    *,
    client: AuthenticatedClient,
    explain: bool | Unset = UNSET,
    counterfactuals: bool | Unset = UNSET,
) -> Response[PastDecisionView | Problem]:
    """A decision by its `decision_id` (the one `X-Decision-Id` and the event log carry): its
    session, version and time. `explain=true` rebuilds the state of that version from the event
    log (the checkpoint at or before it, or the creation, and the events up to it) and explains
    it; the numbers are those `GET /v1/sessions/{id}/decision` gave at that version. An erased
    session's decisions are gone with it (404).

     With API keys on, needs a key of role `robot` or above.

    Args:
        decision_id (UUID):
        explain (bool | Unset):
        counterfactuals (bool | Unset):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[PastDecisionView | Problem]
    """

    kwargs = _get_kwargs(
        decision_id=decision_id,
        explain=explain,
        counterfactuals=counterfactuals,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    decision_id: UUID,
    *,
    client: AuthenticatedClient,
    explain: bool | Unset = UNSET,
    counterfactuals: bool | Unset = UNSET,
) -> PastDecisionView | Problem | None:
    """A decision by its `decision_id` (the one `X-Decision-Id` and the event log carry): its
    session, version and time. `explain=true` rebuilds the state of that version from the event
    log (the checkpoint at or before it, or the creation, and the events up to it) and explains
    it; the numbers are those `GET /v1/sessions/{id}/decision` gave at that version. An erased
    session's decisions are gone with it (404).

     With API keys on, needs a key of role `robot` or above.

    Args:
        decision_id (UUID):
        explain (bool | Unset):
        counterfactuals (bool | Unset):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        PastDecisionView | Problem
    """

    return sync_detailed(
        decision_id=decision_id,
        client=client,
        explain=explain,
        counterfactuals=counterfactuals,
    ).parsed


async def asyncio_detailed(
    decision_id: UUID,
    *,
    client: AuthenticatedClient,
    explain: bool | Unset = UNSET,
    counterfactuals: bool | Unset = UNSET,
) -> Response[PastDecisionView | Problem]:
    """A decision by its `decision_id` (the one `X-Decision-Id` and the event log carry): its
    session, version and time. `explain=true` rebuilds the state of that version from the event
    log (the checkpoint at or before it, or the creation, and the events up to it) and explains
    it; the numbers are those `GET /v1/sessions/{id}/decision` gave at that version. An erased
    session's decisions are gone with it (404).

     With API keys on, needs a key of role `robot` or above.

    Args:
        decision_id (UUID):
        explain (bool | Unset):
        counterfactuals (bool | Unset):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[PastDecisionView | Problem]
    """

    kwargs = _get_kwargs(
        decision_id=decision_id,
        explain=explain,
        counterfactuals=counterfactuals,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    decision_id: UUID,
    *,
    client: AuthenticatedClient,
    explain: bool | Unset = UNSET,
    counterfactuals: bool | Unset = UNSET,
) -> PastDecisionView | Problem | None:
    """A decision by its `decision_id` (the one `X-Decision-Id` and the event log carry): its
    session, version and time. `explain=true` rebuilds the state of that version from the event
    log (the checkpoint at or before it, or the creation, and the events up to it) and explains
    it; the numbers are those `GET /v1/sessions/{id}/decision` gave at that version. An erased
    session's decisions are gone with it (404).

     With API keys on, needs a key of role `robot` or above.

    Args:
        decision_id (UUID):
        explain (bool | Unset):
        counterfactuals (bool | Unset):

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        PastDecisionView | Problem
    """

    return (
        await asyncio_detailed(
            decision_id=decision_id,
            client=client,
            explain=explain,
            counterfactuals=counterfactuals,
        )
    ).parsed
